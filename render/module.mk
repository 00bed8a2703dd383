# render/: finesse-render (OSMesa, off-screen).
# A stage is listed here once its <stage>.c exists.
render_STAGES := render report
