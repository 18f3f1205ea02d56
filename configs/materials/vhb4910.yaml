# 3M VHB 4910 acrylic elastomer: Hossain, Vu & Steinmann (2012), three-branch generalized Maxwell
# set at 50 % deformation (the paper's ref. [31]; see MODEL.md §1). Shear moduli in Pa, times in s.
# Load with: visco_gym.model.Material.from_dict(yaml.safe_load(open(path)))
name: VHB 4910
nu: 0.48
s_inf: 13.7e+3
s: [56.4e+3, 31.5e+3, 19.8e+3]
tau: [0.82, 10.7, 500.0]
