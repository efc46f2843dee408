# The literal kPa reading of the paper's kappa_g = 0.1, K = 0.03 (MODEL.md §8.8): the
# elastic driving force is about a thousand times stiffer than kappa_g, so kappa_g barely
# matters and growth completes within about 1e-3 time units. Compare media-hgo-kg0.1.
name: media-hgo-kg0.1-literal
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
  growth_energy: {law: quadratic, kappa_g: 0.1, kappa_hat: 0.0}
  dissipation: {law: quadratic, K: 0.03}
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
