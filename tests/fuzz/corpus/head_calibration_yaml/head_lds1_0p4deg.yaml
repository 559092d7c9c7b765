# Produced by the twin itself: the self-calibration of scenarios/hal_calibration_distances.yaml (seed 5,
# 90 D-optimal poses at the corner of wall A, wall west and the floor) against the simulated head's
# 0.4 deg rotation error of lds_1 (estimated 0.401 +- 0.014 deg). Used by scenarios/paper_experiment.yaml,
# paper_simplified_model.yaml and operator_console.yaml.
# waco-twin laser head calibration: T_nominal_true per sensor (lds_0..2)
sensors:
  - rotation_rad:
      - 0.0035008677021369657
      - -0.0030447291487256957
      - 0
    offset_m:
      - 0.00097653754941884048
      - 0.0010868975984779071
      - 0.00028393768985078544
    rotation_sigma_rad:
      - 0.0012384740935147045
      - 0.0011251506932333916
      - 0
    offset_sigma_m:
      - 0.00039199704203732929
      - 0.00042080790035965872
      - 0.00033550096744527409
  - rotation_rad:
      - -7.6900768915514809e-05
      - 0.0070001165798556902
      - 0
    offset_m:
      - -0.00029387910550717622
      - -0.00021203375671843711
      - 7.4317970819773909e-05
    rotation_sigma_rad:
      - 0.00014186997460339501
      - 0.00023588301031976505
      - 0
    offset_sigma_m:
      - 0.00036554337334132885
      - 0.00020180774589447081
      - 0.00039471555513116274
  - rotation_rad:
      - -0.00022281992491290052
      - -0.00018856538004465874
      - 0
    offset_m:
      - 0.00020184904414185216
      - -8.5241675534229134e-05
      - 0.00041564933471231855
    rotation_sigma_rad:
      - 0.00024254239099018153
      - 0.00036151054520927714
      - 0
    offset_sigma_m:
      - 0.00040937042448587754
      - 0.0002113880952636183
      - 0.00033733506260474666
rms_residual_m: 0.00076864498012218748
beams_used: 259
note: 259 beams, rms 0.768645 mm
