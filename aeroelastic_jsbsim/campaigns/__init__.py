"""Runs of many cases and what they produce: manoeuvres, batches on Dask, gust loads, the report, plots.

``maneuvers`` (a case, a manoeuvre, a JSBSim script), ``batch`` (Dask campaigns),
``cluster_certs`` (TLS certificates for a Dask cluster), ``envelope`` (campaigns with the
set-up done once, no shared folder), ``store`` (Parquet histories), ``correlated`` (critical
loads, potatoes), ``gust_loads`` (the CS-25 gust sweep), ``report`` (the paper's validation
report), ``plotting`` (matplotlib).
"""

from aeroelastic_jsbsim._lazy import lazy_public

_PUBLIC = {
    "ManeuverCase": ".maneuvers",
    "ManeuverResult": ".maneuvers",
    "run_maneuver": ".maneuvers",
    "run_script": ".maneuvers",
    "make_certificates": ".cluster_certs",
    "run_campaign": ".envelope",
    "critical_loads": ".correlated",
    "HistoryWriter": ".store",
    "compute": ".report",
    "write_report": ".report",
}
__all__ = sorted(_PUBLIC)

__getattr__, __dir__ = lazy_public(__name__, _PUBLIC)
