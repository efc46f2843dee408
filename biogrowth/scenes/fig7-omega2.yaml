# Paper Fig. 7: circumferential eigenstrain omega2 = 0.1 (the paper states no value, MODEL.md §8.7); kappa_g = 1 kPa.
# Units (MODEL.md §8.8): the paper's kappa_g and K are read in MPa (kappa_g = 0.1 -> 100 kPa,
# 0.001 -> 1 kPa; K = 0.03 -> 30 kPa); the literal kPa reading is shipped as *-literal scenes.
# Axial (MODEL.md §8.7): lam = 1 until t_h = 5, then the wall force reached there is held.
name: fig7-omega2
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
  growth_energy: {law: quadratic, kappa_g: 1.0, kappa_hat: 0.0}
  dissipation: {law: quadratic, K: 30.0}
  eigenstrain: {omega1: 0.0, omega2: 0.1}
loading:
  pressure:
  - [0, 0.0]
  - [5, 5.36]
  - [10, 6.7]
  - [20.0, 6.7]
  axial: {stretch: 1.0, force_control_from: 5.0}
growth: {homeostatic_time: 5.0, onset_time: 10.0}
run:
  end_time: 20.0
  output_times: [5.0, 10.0, 20.0]
  steady_state: true
  rtol: 1.0e-06
  nodes_per_layer: 12
