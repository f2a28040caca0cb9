"""Classic control: small continuous-state tasks from the RL literature."""
