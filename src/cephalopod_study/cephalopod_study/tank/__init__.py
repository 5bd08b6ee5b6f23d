"""Tank recordings: tracker exports read into SI units, cleaned, smoothed and aligned with a run (docs/TANK_DATA.md).

formats (the exporters' files and their units), signal (smoothing, noise,
start and end of motion), prepare (frame timing, tracking defects, the rest
and the noise of a recording), compare (the fitted time offset and the
paper's metrics against a run), cli (the ``tank_compare`` command). Used by
``identify`` and by ``tank_compare`` alike.
"""
