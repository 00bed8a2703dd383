# solver/: elements, materials, loads, contact, enforcement; finesse-forward, finesse-enforce.
# A stage is listed here once its <stage>.c exists.
solver_STAGES := forward enforce
