"""What a person looks at after a run: the HTML report and the MCAP recording.

Both are built from the run's trace records and the camera images the world
handed to a :class:`~executor.report.frames.FrameStore` (kept only when a
report or a recording was asked for).
"""
