# DPF gains tuned on the train and val suites only (never test/ood). Written by
# `crane-rl tune-dpf`; delays are delay_fraction x the measured cable's period
# (tau_in/tau_out are unused then and kept at the thesis's values).
tower_crane:
  description: DPF tuned on tower_val + 16 train-sampler scenarios (crane-rl tune-dpf
    --crane tower); mean rms_sway_deg 2.5318
  k_in: 0.6
  k_out: 0.6
  tau_in: 0.56
  tau_out: 0.56
  filter_half_width_s: 0.5
  delay_fraction: 0.22
  tracking:
    kp:
    - 2.0
    - 2.0
    feedforward: true
    brake_fraction: 0.5
    lead_s: null
ship_crane:
  description: DPF tuned on ship_val + 4 train-sampler scenarios (crane-rl tune-dpf
    --crane ship); mean rms_sway_deg 8.6884
  k_in: 0.3
  k_out: 0.3
  tau_in: 2.5
  tau_out: 2.5
  filter_half_width_s: 1.5
  delay_fraction: 0.22
  tracking:
    kp:
    - 0.2
    - 0.2
    feedforward: true
    brake_fraction: 0.5
    lead_s: null
