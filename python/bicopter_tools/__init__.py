"""The bicopter toolkit's Python side (installed editable into .venv by scripts/setup.sh).

| module | what |
|---|---|
| `fmu` | the one FMU wrapper over FMPy (`Fmu`) and two FMUs closed by variable name (`Pair`) |
| `scenarios` | the paper's scenarios for the FMU loop, the one table every tool reads |
| `results` | the one reader of the CSV logs and result tables, and the CSV writer |
| `closed_loop` | the FMPy closed loop of the controller and plant FMUs (`bicopter-closed-loop`) |
| `campaign` | the Dask campaign engine over the FMUs (`bicopter-campaign`) |
| `plots` | the paper's figures from the logs (`bicopter-plots`) |
| `numpy_filter` | an independent numpy implementation of the eq. (46) filter, for cross-checks |
"""
import os


def repo_root():
    """The repository: `BICOPTER_ROOT`, or the checkout this package lives in (python/..)."""
    env = os.environ.get("BICOPTER_ROOT")
    if env:
        return env
    return os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


ROOT = repo_root()


def tuned_gains():
    """The estimator gains tuned for flight, `{"k_p": ..., "k_b": ...}`: `[estimator]` of the
    flight configuration drone/flight.toml, their one home (the native simulator reads the
    same file)."""
    import tomllib

    with open(os.path.join(ROOT, "drone", "flight.toml"), "rb") as f:
        e = tomllib.load(f)["estimator"]
    return {"k_p": float(e["k_p"]), "k_b": float(e["k_b"])}
