# The isotropic case as printed: p0 = 0.4 mu = 1.2 kPa, dp0 = 0.1 mu. It is unreachable: the
# neo-Hookean tube's pressure never exceeds mu/lam ln(Ro/Ri) = 0.936 kPa (MODEL.md §8.9), so
# running it stops with a limit-point error naming both pressures.
name: media-neohookean-literal
layers:
- name: media
  inner_radius: 0.71
  outer_radius: 0.97
  elastic: {law: neo-hookean, mu: 3.0}
  growth_energy: {law: quadratic, kappa_g: 1.0, kappa_hat: 0.0}
  dissipation: {law: quadratic, K: 30.0}
loading:
  pressure:
  - [0, 0.0]
  - [5, 1.2]
  - [10, 1.5]
  - [20.0, 1.5]
  axial: {stretch: 1.0, force_control_from: 5.0}
growth: {homeostatic_time: 5.0, onset_time: 10.0}
run:
  end_time: 20.0
  output_times: [5.0, 10.0, 20.0]
  steady_state: true
  rtol: 1.0e-06
  nodes_per_layer: 12
