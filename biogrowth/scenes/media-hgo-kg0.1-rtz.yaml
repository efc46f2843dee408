# Part II (MODEL.md §11): the HGO media of Figs. 1-3, kappa_g = 100 kPa (MPa reading, MODEL.md §8.8),
# growing anisotropically in every direction, F_g = diag(g_r, g_t, g_z), with the same kappa_g and K
# in each; run with run.opening_angle to follow residual stress (MODEL.md §12, docs/residual-stress.md).
name: media-hgo-kg0.1-rtz
layers:
- name: media
  inner_radius: 0.71
  outer_radius: 0.97
  elastic:
    law: hgo
    mu: 3.0
    k1: 2.36
    k2: 0.84
    fiber_angles: [29.0, -29.0]
  growth_energy: {law: quadratic, kappa_g: 100.0, kappa_hat: 0.0}
  dissipation: {law: quadratic, K: 30.0}
loading:
  pressure:
  - [0, 0.0]
  - [5, 5.36]
  - [10, 6.7]
  - [20.0, 6.7]
  axial: {stretch: 1.0, force_control_from: 5.0}
growth: {homeostatic_time: 5.0, onset_time: 10.0, directions: [r, t, z]}
run:
  end_time: 20.0
  output_times: [5.0, 10.0, 20.0]
  steady_state: true
  opening_angle: true
  rtol: 1.0e-06
  nodes_per_layer: 12
