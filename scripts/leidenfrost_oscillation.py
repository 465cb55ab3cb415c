"""Table of the levitating cluster's oscillation: centre-of-mass spectrum (frequency, damping,
amplitude with jackknife errors) and the cluster's top and temperature in the laboratory and
co-moving frames against the hydrodynamics (granular.analysis.oscillation).

    python scripts/leidenfrost_oscillation.py --runs RUN5.nc RUN7.nc --hydro HYD5.nc HYD7.nc \\
        --cases fig5 fig7 --csv osc.csv --html osc.html

Under Snakemake ``script:``: input ``runs``, ``hydro``; output ``csv``, ``html``; params ``cases``, ``segments``.
"""
import argparse
import sys

from granular.workflow import entry

COLUMNS = ["case", "N", "seed", "H", "L", "periods_measured",
           "f0", "f0_err", "f_moment", "f_moment_err", "period", "period_err", "f0_H", "f0_H_err",
           "gamma", "gamma_err", "Q", "Q_err", "resonance", "amplitude", "amplitude_err", "rms", "rms_err",
           "kurtosis", "kurtosis_err",
           "w_lab", "w_lab_err", "w_co", "w_co_err", "w_hydro", "w_excess", "explained_width", "explained_width_err",
           "y_top_lab", "y_top_co", "y_top_hydro", "lnT_excess_lab", "lnT_excess_co", "explained_T_excess",
           "T_peak_lab", "T_peak_co", "T_peak_hydro"]


def parser():
    from granular.analysis.oscillation import SEGMENTS

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", nargs="+", required=True, help="Leidenfrost run files")
    p.add_argument("--hydro", nargs="*", default=[], help="hydrodynamic solution per run (same order)")
    p.add_argument("--cases", nargs="*", default=[], help="case label per run")
    p.add_argument("--segments", type=int, default=SEGMENTS, help="segments of the centre-of-mass series (>= 2)")
    p.add_argument("--csv", required=True)
    p.add_argument("--html", required=True)
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    if args.hydro and len(args.hydro) != len(args.runs):
        print(f"leidenfrost_oscillation: error: {len(args.hydro)} --hydro files for {len(args.runs)} runs",
              file=sys.stderr)
        return 2
    if args.segments < 2:
        print(f"leidenfrost_oscillation: error: --segments {args.segments} must be >= 2", file=sys.stderr)
        return 2
    import pandas as pd
    import xarray as xr

    from granular.analysis import oscillation, tables

    rows = []
    for i, path in enumerate(args.runs):
        with xr.open_dataset(path) as ds:
            ds = ds.load()
        hyd = None
        if args.hydro:
            with xr.open_dataset(args.hydro[i]) as h:
                hyd = h.load()
        row, _ = oscillation.run_summary(ds, hyd, args.segments)
        row["case"] = args.cases[i] if i < len(args.cases) else path
        rows.append(row)
    df = pd.DataFrame(rows)
    df = df[[c for c in COLUMNS if c in df.columns]]
    tables.write_table(df, args.csv, args.html, "The levitating cluster's oscillation (laboratory vs co-moving frame)",
                       note="Heights and widths in d; f0 in cycles per time unit of the run, f0_H in units of "
                            "sqrt(g/H); explained_width = 1 - w_co^2/w_lab^2; lnT_excess = mean ln(T_MD/T_hydro) "
                            "within 10 d above the top; explained_T_excess = 1 - lnT_excess_co/lnT_excess_lab.")
    print(df.T.to_string(), file=sys.stderr)
    return 0


def from_snakemake(smk):
    return ["--runs", *smk.input.runs, "--hydro", *smk.input.hydro, "--cases", *smk.params.cases,
            "--segments", str(smk.params.segments), "--csv", smk.output.csv, "--html", smk.output.html]


if __name__ == "__main__":
    code = entry.run(main, globals(), from_snakemake)
    if code:
        raise SystemExit(code)
