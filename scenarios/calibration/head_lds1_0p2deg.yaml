# Produced by the twin itself: the self-calibration of scenarios/hal_calibration_distances.yaml (seed 5,
# 90 D-optimal poses at the corner of wall A, wall west and the floor) against the simulated head's
# 0.2 deg rotation error of lds_1 (estimated 0.189 deg). Used by scenarios/paper_experiment.yaml.
# waco-twin laser head calibration: T_nominal_true per sensor (lds_0..2)
sensors:
  - rotation_rad:
      - 0.0036886819154096262
      - -0.0030947864282811896
      - 0
    offset_m:
      - 0.00098621980599164537
      - 0.0010958777448799623
      - 0.00026600377026576952
    rotation_sigma_rad:
      - 0.0012384218155991578
      - 0.0011262790545471183
      - 0
    offset_sigma_m:
      - 0.00039235583225348325
      - 0.00042087656738684523
      - 0.00033562560349982492
  - rotation_rad:
      - -9.3874732116234596e-05
      - 0.003300838311959401
      - 0
    offset_m:
      - -0.00022623688740659105
      - -0.00015007285298453921
      - 8.4415206813051504e-05
    rotation_sigma_rad:
      - 0.00013934256231494532
      - 0.0002337790048029447
      - 0
    offset_sigma_m:
      - 0.00036111405638736954
      - 0.00018656613565149307
      - 0.00039246243781037172
  - rotation_rad:
      - -0.00024793639484570982
      - -2.9736463381648361e-05
      - 0
    offset_m:
      - 2.8412069657548994e-05
      - -0.00011242831932420898
      - 0.0005733245981092344
    rotation_sigma_rad:
      - 0.00024248724362512029
      - 0.0003611058266559187
      - 0
    offset_sigma_m:
      - 0.00040956863553341384
      - 0.00021196194409151965
      - 0.00033592653128017926
rms_residual_m: 0.0007691147063107705
beams_used: 261
note: 261 beams, rms 0.769115 mm
