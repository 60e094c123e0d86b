# DPF gains tuned on the train and val suites only (never test/ood/robust). Written by
# `crane-rl tune-dpf`; delays are delay_fraction x the measured cable's period
# (tau_in/tau_out are unused then and kept at the thesis's values). <crane>_crane: tuned for
# benchmark v0 (unfiltered, mean RMS sway); <crane>_crane_v1: for v1 (filtered, IQM v1 score).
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
tower_crane_v1:
  description: DPF tuned for benchmark v1 on tower_v1_val + 32 train-sampler scenarios
    (crane-rl tune-dpf --crane tower); IQM v1 score 1.0572
  k_in: 0.6
  k_out: 0.6
  tau_in: 0.56
  tau_out: 0.56
  filter_half_width_s: 0.5
  delay_fraction: 0.25
  tracking:
    kp:
    - 2.0
    - 2.0
    feedforward: true
    brake_fraction: 0.5
    lead_s: null
ship_crane_v1:
  description: DPF tuned for benchmark v1 on ship_v1_val + 8 train-sampler scenarios
    (crane-rl tune-dpf --crane ship); IQM v1 score 1.2332
  k_in: 0.3
  k_out: 0.3
  tau_in: 2.5
  tau_out: 2.5
  filter_half_width_s: 1.5
  delay_fraction: 0.28
  tracking:
    kp:
    - 0.2
    - 0.2
    feedforward: true
    brake_fraction: 0.5
    lead_s: null
