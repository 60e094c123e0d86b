# Delayed-position feedback gains (seed thesis, chapters 4-5). Loaded by crane_rl.control.dpf.load_dpf_gains.
# Each entry: k_in, k_out (gains, |k| < 1), tau_in, tau_out (delays, s), optional tracking
# (PD tracking of the reference drive positions: kp in 1/s per drive, feedforward, brake_fraction).
# Kp is kept at or below ~1/3 of the pendulation frequency: with the reference-rate feedforward it
# only corrects drift, and a stiffer loop runs away when a drive saturates in acceleration
# (measured, ship crane worst case, 300 s, drives limited to 1 deg/s^2: peak sway 2.2 deg at
# Kp = 0.2, 14 deg at 0.5, 62 deg at 1.0; with 2 deg/s^2 drives Kp = 2 gives a smaller steady
# swing, 0.04 vs 0.10 deg, but a larger start-up peak, 1.61 vs 1.38 deg).
# filter_half_width_s: half-width of the centred cubic Savitzky-Golay fit through which the law reads
# the delayed sway angles and rates (crane_rl.control.delay_line; 0 = unfiltered). Used by the `dpf`
# policy on the benchmark-v1 envs only (v0 keeps the thesis's unfiltered law). Chosen by measurement
# on ship_test / tower_test with the suites' sensor noise (results/dpf_filter/README.md).

ship_crane:
  description: "Full-scale T-ACS crane, 27.1 m cable (T = 10.44 s); seed 4.1: k = 0.1, tau = 2.5 s (about T/4)"
  k_in: 0.1
  k_out: 0.1
  tau_in: 2.5
  tau_out: 2.5
  filter_half_width_s: 1.5  # rate gain 0.999 at Omega = 0.60 rad/s, rate noise / 78 (20 Hz)
  tracking:
    kp: [0.2, 0.2]   # 1/s, about 0.33 x the pendulation frequency (0.60 rad/s)

ship_scale_model:
  description: "1:24 scale model of the T-ACS crane, 1 m cable (T = 2.01 s); seed 5.2: k = 0.1, tau = 0.5 s"
  k_in: 0.1
  k_out: 0.1
  tau_in: 0.5
  tau_out: 0.5
  tracking:
    kp: [1.0, 1.0]   # 1/s, about 0.32 x the pendulation frequency (3.13 rad/s)

tower_crane:
  description: "Scale-model tower crane, 1 m cable (T = 2.01 s); seed 5.4: k = 0.4, tau = 0.56 s (0.28 T)"
  k_in: 0.4
  k_out: 0.4
  tau_in: 0.56
  tau_out: 0.56
  filter_half_width_s: 0.5  # the longest tau - lead allows at 20 Hz; rate gain 0.987 at Omega = 3.13 rad/s
  tracking:
    kp: [2.0, 2.0]   # 1/s; the lab drives do not saturate, so a stiffer loop is safe
