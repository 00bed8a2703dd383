# meshing/: finesse-synth, finesse-loft, finesse-annulus, finesse-target.
# A stage is listed here once its <stage>.c exists.
meshing_STAGES := synth loft annulus target
