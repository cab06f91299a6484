"""The live app (apps/live.py): a scenario's walk in real time in Meshcat, with push buttons,
sliders, pause, reset and a controller choice (`controls`), telemetry in the scene
(`telemetry`) and the loop that runs it and saves the record (`session`)."""
