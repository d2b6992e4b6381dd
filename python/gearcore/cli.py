"""The ``gearcore`` command (also ``python -m gearcore``).

    gearcore                      the same as ``gearcore paper --out gearcore-paper``
    gearcore paper --out DIR      the paper's four cases: figures, summary.json, signatures.txt
    gearcore simulate -o FILE     one simulation to .npz (all arrays) or .wav (for listening)
    gearcore analyze FILE         indicators, diagnosis and plots of a .npz, .wav or .csv record

Errors in arguments or files print one line on stderr and exit with status 2 (arguments)
or 1 (files, computation), never a traceback.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn, Optional

from .diagnosis.verdict import diagnose, indicators
from .dynamics.simulation import simulate
from .io.records import QUANTITIES, read_record, save_npz, save_wav
from .model.defects import GEARS
from .model.gear import GearPair
from .model.loads import PumpTorque
from .model.stiffness import RectangularStiffness
from .paper import CASES, PaperSettings, paper_defects, run_paper, table

DEFAULT_OUT = "gearcore-paper"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, not argparse's usage block
        command = self.prog.split()[-1] if " " in self.prog else ""
        hint = f"gearcore {command} --help".replace("gearcore  --help", "gearcore --help")
        self.exit(2, f"gearcore: error: {message} (see {hint})\n")


def _model_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--speed", type=float, default=550.0, help="pinion speed, rpm (default 550)")
    p.add_argument("--torque", type=float, default=20.0, help="mean pinion torque, N m (default 20)")
    p.add_argument(
        "--severity",
        type=float,
        default=0.3,
        help="localised defect severity in (0, 1); distributed ones get a third (default 0.3)",
    )
    p.add_argument("--tooth", type=int, default=0, help="defective tooth, first of the spall (default 0)")
    p.add_argument("--gear", choices=GEARS, default="pinion", help="defective gear (default pinion)")
    p.add_argument("--duration", type=float, default=2.0, help="record length, s (default 2)")
    p.add_argument("--fs", type=float, default=20_000.0, help="sampling rate, Hz (default 20000)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="gearcore", description="Gear dynamics and defect diagnosis after Fakhfakh, Chaari & Haddar (2005)."
    )
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    paper = sub.add_parser("paper", help="simulate the paper's four cases, write figures and a summary")
    paper.add_argument("--out", default=DEFAULT_OUT, help=f"output folder (default ./{DEFAULT_OUT})")
    paper.add_argument("--no-figures", action="store_true", help="write summary.json and signatures.txt only")
    _model_options(paper)

    sim = sub.add_parser("simulate", help="simulate one case and save it (.npz or .wav)")
    sim.add_argument("-o", "--output", required=True, help="output file, .npz (all arrays) or .wav (one quantity)")
    sim.add_argument("--case", choices=CASES, default="healthy", help="which of the paper's cases (default healthy)")
    sim.add_argument(
        "--pump",
        type=float,
        default=0.0,
        help="relative torque fluctuation of the injection pump at f_i = 6 f2 (default 0)",
    )
    sim.add_argument(
        "--quantity", choices=QUANTITIES, default="acceleration", help="what a .wav holds (default acceleration)"
    )
    _model_options(sim)

    ana = sub.add_parser("analyze", help="indicators, diagnosis and plots of a recorded or simulated signal")
    ana.add_argument("file", help=".npz, .wav, .csv or .csv.gz")
    ana.add_argument("--fs", type=float, help="sampling rate, Hz (required for .csv)")
    ana.add_argument("--column", help=".csv column, by name or index (default the first)")
    ana.add_argument("--key", help=".npz array (default q)")
    ana.add_argument("--speed", type=float, help="pinion speed, rpm (from the .npz if it has it)")
    ana.add_argument("--teeth", type=int, nargs=2, metavar=("Z1", "Z2"), help="tooth counts (default 22 44)")
    ana.add_argument("--baseline", help="a healthy record of the same machine, same format")
    ana.add_argument("--out", default="gearcore-analysis", help="folder for the plots (default ./gearcore-analysis)")
    ana.add_argument("--no-figures", action="store_true", help="print the indicators only")
    return parser


def _settings(args: argparse.Namespace) -> PaperSettings:
    return PaperSettings(
        speed_rpm=args.speed,
        torque=args.torque,
        severity=args.severity,
        tooth=args.tooth,
        gear=args.gear,
        duration=args.duration,
        fs=args.fs,
    )


def _progress(total: int):
    try:
        from tqdm import tqdm
    except ImportError:  # progress is a nicety: run without it
        return None, None
    bar = tqdm(total=total, desc="simulating", unit="case", leave=False, disable=None)
    return bar, lambda name: (bar.set_postfix_str(name), bar.update(1))


def cmd_paper(args: argparse.Namespace) -> int:
    settings = _settings(args)
    pair = GearPair()
    stiffness = RectangularStiffness()
    f0 = math.sqrt(stiffness.mean / pair.equivalent_mass) / (2 * math.pi)
    f1, f2 = pair.shaft_frequencies(settings.speed_rpm)
    print("gearcore: the spur gear pair of Fakhfakh, Chaari & Haddar (2005)")
    print(
        f"  teeth {pair.z1}/{pair.z2}, module {pair.module * 1e3:g} mm, equivalent mass {pair.equivalent_mass:.5f} kg, "
        f"elastic mode {f0:.0f} Hz"
    )
    print(
        f"  {settings.speed_rpm:g} rpm: mesh {pair.mesh_frequency(settings.speed_rpm):.3f} Hz, pinion {f1:.4f} Hz, "
        f"wheel {f2:.4f} Hz; torque {settings.torque:g} N m; {settings.duration:g} s at {settings.fs:g} Hz per case"
    )
    defects = paper_defects(settings)
    print(
        f"  defects on the {settings.gear}: crack on tooth {settings.tooth} (severity {settings.severity:g}), "
        f"half-sine spall over teeth {settings.tooth}-{settings.tooth + 4} (peak {settings.severity / 3:.3g}), "
        f"uniform {settings.severity / 3:.3g} on all teeth"
    )
    assert len(defects) == 4
    bar, progress = _progress(len(CASES))
    try:
        summary, written, elapsed = run_paper(settings, Path(args.out), figures=not args.no_figures, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    print()
    print(table(summary))
    print()
    print(f"wrote {len(written)} files to {Path(args.out).resolve()} in {elapsed:.1f} s:")
    for path in written:
        print(f"  {path.name}")
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    settings = _settings(args)
    output = Path(args.output)
    if output.suffix.lower() not in (".npz", ".wav"):
        raise ValueError(f"--output: expected a .npz or .wav file name, got {output.name!r}")
    pair = GearPair()
    if not 0.0 <= args.pump < 1.0:
        raise ValueError(f"--pump: expected a relative fluctuation in [0, 1), got {args.pump}")
    torque = (
        PumpTorque.for_pair(pair, settings.speed_rpm, settings.torque, (args.pump,))
        if args.pump > 0
        else settings.torque
    )
    result = simulate(
        pair,
        defects=paper_defects(settings)[args.case],
        speed_rpm=settings.speed_rpm,
        torque=torque,
        duration=settings.duration,
        fs=settings.fs,
    )
    if output.suffix.lower() == ".npz":
        save_npz(output, result)
        what = "t, q, velocity, acceleration, stiffness, mesh_force"
    else:
        save_wav(output, getattr(result, args.quantity), result.fs)
        what = f"{args.quantity} as 16-bit PCM at {round(result.fs)} Hz"
    pump = (
        f", pump fluctuation {args.pump:g} at {6 * pair.shaft_frequencies(settings.speed_rpm)[1]:.2f} Hz"
        if args.pump > 0
        else ""
    )
    print(
        f"gearcore: simulated {args.case} ({settings.duration:g} s at {settings.fs:g} Hz, {settings.speed_rpm:g} rpm, "
        f"{settings.torque:g} N m{pump}); wrote {what} to {output}"
    )
    return 0


def cmd_analyze(args: argparse.Namespace) -> int:
    record = read_record(args.file, fs=args.fs, column=args.column, key=args.key)
    assert record.fs is not None
    teeth = tuple(args.teeth) if args.teeth else (record.teeth or (22, 44))
    pair = GearPair(z1=teeth[0], z2=teeth[1])
    speed = args.speed if args.speed is not None else record.speed_rpm
    duration = record.x.size / record.fs
    print(f"gearcore: {args.file} [{record.name}]: {record.x.size} samples at {record.fs:g} Hz ({duration:.3g} s)")
    d = record.x - record.x.mean()
    rms = float((d**2).mean() ** 0.5)
    print(
        f"  rms {rms:.4g}, kurtosis {float((d**4).mean() / rms**4):.3f}, crest factor {float(abs(d).max() / rms):.3f}"
    )
    gear = None
    if speed is None:
        print("  no --speed: gear indicators and the diagnosis need the pinion speed (rpm)")
    else:
        from .signal.readings import gear_frequencies

        gear = gear_frequencies(pair, speed)
        base = None
        if args.baseline:
            b = read_record(args.baseline, fs=record.fs, column=args.column, key=args.key)
            base = indicators(b.x, record.fs, pair, speed)
        result = diagnose(record.x, record.fs, pair, speed, baseline=base)
        lines = f"fe {gear.fe:.3f} Hz, f1 {gear.f1:.4f} Hz, f2 {gear.f2:.4f} Hz"
        print(f"  gear {pair.z1}/{pair.z2} at {speed:g} rpm: {lines}")
        for name, value in result.indicators.as_dict().items():
            if name in ("rms", "kurtosis", "crest_factor"):
                continue
            shown = ", ".join(f"{v:.4g}" for v in value[:4]) if isinstance(value, list) else f"{value:.4g}"
            ratio = f"   x{result.ratios[name]:.3g} of baseline" if result.ratios and name in result.ratios else ""
            print(f"  {name:18s} {shown}{ratio}")
        print(
            f"  verdict: {result.verdict}"
            + (f" ({result.gear})" if result.gear and "distributed" in result.verdict else "")
        )
        for reason in result.reasons:
            print(f"    - {reason}")
    if not args.no_figures:
        written = _analysis_figures(record.x, record.fs, gear, Path(args.out), Path(args.file).name)
        print(f"  wrote {', '.join(p.name for p in written)} to {Path(args.out).resolve()}")
    return 0


def _analysis_figures(x, fs: float, gear, out: Path, name: str) -> list[Path]:
    from matplotlib.figure import Figure

    from . import plot

    out.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(7.5, 5.5), layout="constrained")
    top, bottom = fig.subplots(2, 1)
    plot.plot_spectrum(x, fs, gear, f_max=min(2000.0, fs / 2), unit="units of the record", ax=top)
    plot.plot_cepstrum(x, fs, gear, tau_max=min(0.5, 0.45 * x.size / fs), ax=bottom)
    fig.suptitle(name)
    stem = Path(name).name.split(".")[0]
    paths = [out / f"{stem}_spectrum_cepstrum.png"]
    fig.savefig(paths[0], dpi=110)
    if gear is not None and gear.fe + 25.0 < fs / 2:
        fig = Figure(figsize=(7.5, 3.4), layout="constrained")
        plot.plot_zoom(x, fs, gear, unit="units of the record", ax=fig.add_subplot())
        paths.append(out / f"{stem}_zoom.png")
        fig.savefig(paths[1], dpi=110)
    return paths


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command is None:  # the README's first command: the paper run into the default folder
        args = build_parser().parse_args(["paper"])
    command = {"paper": cmd_paper, "simulate": cmd_simulate, "analyze": cmd_analyze}[args.command]
    try:
        return command(args)
    except (ValueError, TypeError) as exc:
        print(f"gearcore: error: {exc}", file=sys.stderr)
        return 2
    except (OSError, MemoryError) as exc:
        print(f"gearcore: error: {exc}", file=sys.stderr)
        return 1
