# Helpers and config validation, shared by every rule file. Every import of the dsac package by
# the rule files is here (the scripts under workflow/scripts/ import what they run themselves;
# the Snakefile reads config/config.yaml once with dsac.study.load_yaml before Snakemake does).
import re
import sys
from pathlib import Path

from dsac.params import ParameterError as _ParameterError

try:
    import dsac
    from dsac import io as dsac_io
    from dsac import reproduction as dsac_reproduction
    from dsac import study as dsac_study
    from dsac.study import describe as dsac_study_describe
    from dsac.study import report as dsac_study_report
    from dsac.plots.paper import FIGURES
except _ParameterError as err:  # an environment dsac refuses (NUMBA_NUM_THREADS=0): one line
    print(f"dsac: error: {err}", file=sys.stderr)
    sys.exit(1)

# Validate on load, before any job: the schema fills the defaults, dsac.study.check_config adds
# the range checks of dsac/params.py, each figure's options and the data it reads (FIGURES).
# (snakemake.utils.validate would do the schema part, but its message is many lines with the
# schema dumped; ours is one line: key, value, allowed.) Snakemake's own loader keeps the last
# of a key given twice, silently: every config file is read once more by dsac.study.load_yaml,
# which refuses that.
try:
    for _configfile in workflow.configfiles:
        dsac_study.load_yaml(_configfile)
    dsac_study.check_config(
        config,
        Path(workflow.current_basedir) / ".." / "schemas" / "config.schema.yaml",
        FIGURES,
    )
except dsac_study.ConfigError as err:
    print(err, file=sys.stderr)
    sys.exit(1)

# `snakemake --configfile my.yaml` merges my.yaml INTO config/config.yaml (Snakemake's rule): the
# paper's sweeps and figures run too, and an axis written one way there and the other way here
# is both. Said once, with the command for a study of one's own.
if workflow.overwrite_configfiles and Path("config/config.yaml").exists() and not getattr(
        workflow.config_settings, "replace_workflow_config", False):
    print("dsac: note: --configfile is merged into config/config.yaml (its sweeps and figures run "
          "too); a study of your own, over the defaults only: dsac study FILE --out DIR",
          file=sys.stderr)



# When the workflow starts (not on a dry run), under results/: remove the temporaries of writers
# on this host that no longer run (a NetCDF file, figure or GIF killed mid-write whose job may
# never run again; dsac.io names them .<name>.<host>.<pid>.tmp), and set to now the times of
# files dated in the future (a clock that ran ahead or was set back: Snakemake refuses an output
# older than its input, so such an input would fail its job on every run until the clock caught
# up).
onstart:
    dsac_io.remove_stale_temporaries_under("results")
    _future = dsac_io.clamp_future_mtimes("results")
    if _future:
        print(f"dsac: {len(_future)} files under results/ were dated in the future (e.g. "
              f"{_future[0]}); their modification times are set to now", file=sys.stderr)


#: every sweep resolved (model defaults merged in): what a shard job receives as params
SWEEPS = {name: dsac_study.resolve_sweep(config, name) for name in config["sweeps"]}
# A merged sweep whose checksum was removed (or that dsac did not write) was changed after its
# job: Snakemake compares times only and would keep it on every rerun. Refused before any job,
# one line (dsac.study.untrusted_files reads each file's /dsac group, not its data).
_untrusted = dsac_study.untrusted_files(SWEEPS)
if _untrusted:
    _more = f" (and {len(_untrusted) - 1} more files)" if len(_untrusted) > 1 else ""
    print(f"dsac: error: {_untrusted[0]}{_more}", file=sys.stderr)
    sys.exit(1)
#: the sweeps with a curves section, resolved for their curves job (rule sweep_curves)
CURVES = {name: dsac_study.resolve_curves(config, name)
          for name, sw in config["sweeps"].items() if sw.get("curves")}
#: what the shard and merge jobs of each sweep ask for (the rules' resources: a profile's
#: set-resources replaces them, its default-resources fills in what they leave out)
JOB_RESOURCES = {name: dsac_study.job_resources(sweep) for name, sweep in SWEEPS.items()}
#: the disk of a job without inputs that writes tables, figures or a small NetCDF file [MB]
#: (Snakemake's own default for a job without inputs is 50,000)
SMALL_JOB_DISK_MB = 1000


def job_resource(rule, key):
    """One resource of a sweep's job, for the job's wildcards (JOB_RESOURCES, or under a
    preset PRESET_RESOURCES of rules/preset.smk)."""

    def get(wildcards):
        preset = getattr(wildcards, "preset", None)
        table = JOB_RESOURCES if preset is None else PRESET_RESOURCES[preset]
        return table[wildcards.sweep][rule][key]

    return get


#: the reproduction section (defaults filled by the schema), checked once more by
#: dsac.reproduction.workflow_config: what the rules of readings.smk receive as params
REPRODUCTION = dsac_reproduction.workflow_config(config["reproduction"])
#: the outputs of the reproduction study (rule readings)
REPRODUCTION_TARGETS = dsac_reproduction.workflow_targets(REPRODUCTION)
#: a params entry of the computing rules, so a new package version recomputes the sweeps
DSAC_VERSION = dsac.__version__
#: the commit of the dsac code that runs (its checkout), read once at parse time: a params entry
#: of rule key_numbers (a new commit redoes the report's front page, nothing else)
DSAC_COMMIT = dsac_study_report.git_commit(Path(dsac.__file__).resolve().parent)
REPORT_DIR = Path(workflow.current_basedir) / ".." / "report"
#: the software of every rule: the dsac package and its pinned-below dependencies
#: (workflow/envs/dsac.yaml; used with --software-deployment-method conda)
CONDA_ENV = "../envs/dsac.yaml"


def _one_of(names):
    """A wildcard pattern matching exactly the given names (never anything when empty)."""
    return "|".join(re.escape(n) for n in sorted(names, key=len, reverse=True)) or "(?!)"


# Only the configured sweeps and figures: other rules may write results/figures/*.png too.
wildcard_constraints:
    sweep=_one_of(config["sweeps"]),
    i=r"\d+",
    figure=_one_of(config["figures"]),


def shard_files(wildcards):
    """The shard files of one sweep (the grid is known in advance: no checkpoint)."""
    n = SWEEPS[wildcards.sweep]["shards"]
    return [f"results/sweeps/{wildcards.sweep}/shard~{i}.nc" for i in range(n)]


def reads_curves(fid, role):
    """Whether figure ``fid`` reads the curves file of the sweep bound to ``role`` (its
    function's Needs says so, e.g. the regime map's role `curves`)."""
    fig = config["figures"][fid]
    need = getattr(FIGURES[fig.get("plot") or fid], "needs", {}).get(role)
    return bool(getattr(need, "curves", False))


def curves_seed_files(wildcards):
    """The merged continuation sweep a sweep's curves are seeded from (none: from points only)."""
    src = CURVES[wildcards.sweep]["curves"]["seeds"]["continuation"]
    return [f"results/sweeps/{src}.nc"] if src else []


def figure_inputs(wildcards):
    """role -> merged sweep file (or the sweep's curves file), for one figure."""
    fid = wildcards.figure
    return {role: f"results/sweeps/{name}.curves.nc" if reads_curves(fid, role)
            else f"results/sweeps/{name}.nc"
            for role, name in config["figures"][fid]["sweeps"].items()}


def figure_data_text(fid):
    """What a figure's caption says it was drawn from: each of its sweeps' axes and fixed
    parameters with units (dsac.study.describe.sweep_summary), whatever config ran."""
    names = dict.fromkeys(config["figures"][fid]["sweeps"].values())
    return " | ".join(dsac_study_describe.sweep_summary(SWEEPS[n]) for n in names)


def figure_caption_file(fid):
    """The report caption of a figure, relative to rules/: report/<fid>.rst, or the generic
    report/figure.rst when the figure has none (yet)."""
    own = REPORT_DIR / f"{fid}.rst"
    return f"../report/{fid}.rst" if own.is_file() else "../report/figure.rst"


def key_numbers_data():
    """The data files the report's key-numbers page links to, relative to results/ (where the
    report is): every sweep, the reproduction tables, basin and maps (rule key_numbers)."""
    out = [f"sweeps/{name}.nc" for name in config["sweeps"]]
    out += [f"sweeps/{name}.curves.nc" for name in CURVES]
    out += [t.removeprefix("results/") for t in REPRODUCTION_TARGETS
            if not t.endswith((".png", ".pdf"))]
    return out + ["reproduction/basin.nc", "reproduction/maps.nc"]


def animation_file():
    return f"results/figures/{config['animation']['filename']}"


def all_targets():
    out = [f"results/sweeps/{name}.nc" for name in config["sweeps"]]
    out += [f"results/sweeps/{name}.curves.nc" for name in CURVES]
    for fig in config["figures"]:
        out += [f"results/figures/{fig}.png", f"results/figures/{fig}.pdf"]
    if config["animation"]["enabled"]:
        out.append(animation_file())
    return out
