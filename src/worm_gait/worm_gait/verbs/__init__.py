"""``worm`` verbs of worm_gait."""
