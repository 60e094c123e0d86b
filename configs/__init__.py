"""Configuration files (YAML) shipped with crane-rl: DPF gains, hyperparameters, suites."""
