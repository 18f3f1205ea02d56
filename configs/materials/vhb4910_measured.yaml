# VHB 4910 measured (Chongran-Zhao/VHB4910_data, single-step-relaxation/original_data/1d5.csv,
# commit a23efd8), fitted by `visco-gym fit-material` (docs/materials.md): shear moduli
# (Pa), relaxation times (s); any environment's `material` (a path or this mapping).
name: VHB 4910 (measured, stretch 1.5)
nu: 0.48
s_inf: 9256.737842302751
s:
- 178553.71131666182
- 32619.269884910173
- 17929.481444005833
- 11951.425890797918
- 7253.21393361716
- 5585.675680372778
- 1759.3352456199823
- 4749.942643738777
tau:
- 0.101
- 0.4784434298007221
- 2.2664169853413707
- 10.736161542825133
- 50.85788070736501
- 240.91701859433348
- 1141.239254194429
- 5406.123
provenance:
  source: stretch_1.5.csv
  test: relaxation
  stretch: 1.5
  gauge_length_m: 0.08
  area_m2: 2.2e-05
  samples: 90104
  fit_until_s: null
  branches: 8
  chosen: 1.5 per decade
  rms_relative_error: 0.004609
  rms_relative_error_after_fit_window: null
  relaxation_times_std:
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  s_inf_std: 1558.3289039885215
  s_std:
  - 1517.519857075059
  - 726.8216892889099
  - 465.8109294078263
  - 211.37287442265037
  - 156.80033993258942
  - 305.74698430937576
  - 1036.0233601365014
  - 2382.0735413192206
  assumption: 'quasi-linear viscoelastic, neo-Hookean: P = int G(t - s) d(l - l^-2)'
  fitted: '2026-12-18'
