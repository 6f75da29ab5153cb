"""``worm bus`` and its subcommands."""
