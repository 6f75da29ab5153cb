"""The worm command verbs of worm_bringup: demo."""
