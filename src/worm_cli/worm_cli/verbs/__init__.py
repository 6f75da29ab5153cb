"""The worm command verbs that worm_common provides: run, topic, launch."""
