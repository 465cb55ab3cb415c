#!/usr/bin/env python
"""Check a workflow configuration without Snakemake: the checks ``snakemake -n`` makes first.

    python scripts/check_config.py config/my.yaml

Reads the file (and its ``extends:`` chain), then checks unknown keys, the schema and the
physics of every run (``granular.workflow.config_check``), and prints the warnings; exits 0 when
the config passes, 2 with one line naming the file and line, or the config entry, when it does
not. Snakemake reads a ``--configfile`` itself before the workflow starts, and for a file that is
not valid YAML says only "Config file is not valid JSON or YAML": this script names the line.
"""
import argparse
import sys

from granular.workflow import entry


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", help="the config file (YAML)")
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    from granular.workflow import config_check, configs

    try:
        warnings = config_check.check_all(configs.load(args.config, defaults=False))
    except (configs.ConfigFileError, configs.ConfigInheritanceError, config_check.ConfigError) as e:
        raise entry.BadInput(str(e).removeprefix("config error: ")) from None
    for w in warnings:
        print(f"check_config.py: warning: {w}", file=sys.stderr)
    print(f"{args.config}: the config passes the workflow's checks", file=sys.stderr)
    return entry.EXIT_OK


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), lambda smk: [smk.input[0]]))
