"""A warning for a record sampled too slowly to hold its own mesh line.

Such a run is legal (the integration itself steps on the stiffness breakpoints, not on the
output grid) but the record is probably not what was meant: a mesh frequency fe above the
output's Nyquist frequency fs_out / 2 aliases to |fe - m fs_out| and every sideband with it,
so the spectrum, the cepstrum and the diagnosis read frequencies that are not there. The
check is on the fundamental fe alone, the least any gear analysis needs; the paper's figures
also use 2 fe, 3 fe, ... which ask for fs_out above 2 k fe for the k-th harmonic.
"""

from __future__ import annotations

from .. import _validate
from .parameters import Case, Record


def warn_if_mesh_aliases(case: Case, record: Record) -> None:
    """A UserWarning naming ``fs`` (and ``speed_rpm``) when fs / decimate < 2 fe.

    For a speed that varies, fe is the highest mesh frequency :attr:`Case.mesh_frequency`
    knows (a ramp's higher end; a callable's value at t = 0).

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warn_if_mesh_aliases(Case(speed_rpm=550.0), Record(fs=300.0))
    >>> print(caught[0].message)
    fs: the output rate 300 Hz is below twice the mesh frequency fe = 201.7 Hz (speed_rpm=550, 22 teeth): ...
    """
    fe = case.mesh_frequency
    rate = record.output_rate
    if rate >= 2.0 * fe:
        return
    if isinstance(case.speed_rpm, (int, float)):
        alias = abs(fe - round(fe / rate) * rate)
        what = f"fe = {fe:.4g} Hz (speed_rpm={case.speed_rpm:g}, {case.pair.z1} teeth): {{}}"
        what += f" (fe appears at {alias:.4g} Hz)"
    else:
        what = f"fe = {fe:.4g} Hz, the highest of the varying speed_rpm: {{}}"
    _validate.warn(
        f"fs: the output rate {rate:g} Hz is below twice the mesh frequency "
        + what.format("the mesh line and its sidebands alias")
        + f"; raise fs to at least {2 * fe:.4g} Hz (or lower decimate), or lower speed_rpm"
    )
