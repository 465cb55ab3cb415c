"""The Snakemake workflow's plumbing: what the rules and entry points need besides physics.

Modules (one job each):
- ``sweep``: the configuration expanded into runs (file names, command-line options, cost).
- ``configs``: configurations that extend another one (``extends:``), the schema's defaults.
- ``config_check``: physical checks of a configuration after its schema (each run's scene built
  without simulating).
- ``entry``: glue that lets every ``scripts/*.py`` run under Snakemake ``script:`` and argparse.
- ``jobcost``: where a finished run's time went, per rule (from Snakemake's benchmark files).
"""
