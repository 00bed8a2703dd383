# metrics/: finesse-bldm, finesse-strain, finesse-report.
# A stage is listed here once its <stage>.c exists.
metrics_STAGES := bldm strain
