"""``worm`` verbs of worm_sim."""
