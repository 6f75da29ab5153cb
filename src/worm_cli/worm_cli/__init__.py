"""worm_cli: the ``worm`` command, its verbs (run, topic, param, launch, doctor) and launcher."""
