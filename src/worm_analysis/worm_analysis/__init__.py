"""
worm_analysis: what a recorded run says, offline.

``worm bag compare`` (hardware against twin, or two runs: joint error, lag, displacement,
tracking, the twin's loop), its Markdown/JSON report and plots, and ``worm bag calibrate``
(the twin's servo response and friction fitted to a run). It reads bags with worm_bag's reader
and replays runs in worm_sim; recording needs none of it.
"""
