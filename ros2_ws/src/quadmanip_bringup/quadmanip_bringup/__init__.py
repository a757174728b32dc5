"""quadmanip_bringup: composition of the bench (runner, graph launcher, recorder, metrics, plots)."""
