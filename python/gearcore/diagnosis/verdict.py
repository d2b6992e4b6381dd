"""A gear defect diagnosis in the paper's terms, from one vibration or transmission-error record.

The paper (section 4 and its conclusion) reads defects this way: a localised defect on one
tooth (a crack) modulates the mesh once per turn of its gear with a *sharp* function, so the
spectrum carries *wide* families of sidebands k fe +- n f_r and the cepstrum rahmonics at the
gear's period 1/f_r; a defect spread over neighbouring teeth (spalling) modulates *smoothly*,
so its sidebands are *narrow*; a defect on every tooth leaves k(t) periodic with the mesh
period and only raises the mesh harmonics, the cepstrum being "indifferent".

The rule implemented, step by step (measured values on the paper's 22/44 pair at 400-800 rpm,
10-40 N m, severities 0.05-0.5, noise-free simulation, in brackets):

1. Modulation. ``sideband_ratio``, the energy of the sidebands k fe +- n f1 and the
   wheel-only sidebands k fe +- n f2 over that of the mesh harmonics k fe, reaches
   :data:`SIDEBAND_RATIO` = 3e-5 (healthy < 5e-6; any defect of severity 0.05 or more
   > 2e-4). With a baseline the
   ratio must also be :data:`BASELINE_FACTOR` = 10 times the baseline's, so that the
   measurement noise of a real record, present in both, does not count as modulation.
2. Which gear. For the 22/44 pair f1 = 2 f2: every pinion sideband k fe +- n f1 is also a
   wheel sideband, and every rahmonic of 1/f2 = 2/f1 is also one of 1/f1 (docs/theory.md section
   5). Only a wheel defect puts energy at the sidebands n f2 that are not multiples of f1
   (odd n), and only a pinion defect puts rahmonics at the quefrencies k/f1 that are not
   multiples of 1/f2 (odd k). ``wheel_share``, the energy of the wheel-only sidebands over all
   sidebands, decides: the wheel if it is at least :data:`WHEEL_SHARE` = 0.25 (pinion
   defects < 1e-3; wheel defects > 0.5). The cepstral prominence at 1/f1 (the 1/f1 peak
   above its neighbouring mesh rahmonics, odd by construction here) agrees and is reported.
3. Localised or distributed. ``spread``, the energy of the faulty gear's sidebands of order
   z/7 < |n| < z/2 over those of order 1 <= |n| <= z/7, is the width of the modulation's
   spectrum: a single tooth modulates over 1/z of a turn, flat up to order z/2, a smooth
   spall over m teeth only up to about z/m. Localised if ``spread`` is at least
   :data:`SPREAD` = 1 (one tooth: 3.6-5.5; a half-sine over 5 teeth: 0.10-0.15). The
   cepstral level alone cannot make this call: it grows with severity as much as with
   sharpness (a 5-tooth spall of peak 0.17 has the 1/f1 prominence of a crack of 0.05).
4. No modulation: with a baseline, a distributed defect on all teeth if the mesh harmonics'
   RMS level is at least :data:`MESH_RISE` = 1.05 times the baseline's (uniform severity s
   raises it by about s: 1.017 at 0.017, 1.11 at 0.1), else healthy. Without a baseline a
   uniform defect cannot be told from a softer healthy gear, and the verdict is healthy.

The baseline must be a healthy record of the same machine at the same speed, load and sensor
(the levels scale with the load).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, Optional, Union

import numpy as np

from .. import _validate
from ..model.gear import GearPair
from ..signal.cepstrum import power_cepstrum
from ..signal.readings import gear_frequencies, rahmonic_amplitudes, sideband_amplitudes
from ..signal.spectrum import power_spectrum
from .condition_indicators import waveform_statistics

SIDEBAND_RATIO = 3e-5
BASELINE_FACTOR = 10.0
WHEEL_SHARE = 0.25
SPREAD = 1.0
MESH_RISE = 1.05
#: Highest mesh harmonic read, and the band limit of the paper's spectra, Hz.
MAX_HARMONICS = 10
BAND = 2000.0

HEALTHY = "healthy"
LOCALISED_PINION = "localised defect on the pinion"
LOCALISED_WHEEL = "localised defect on the wheel"
DISTRIBUTED = "distributed defect"


@dataclass(frozen=True)
class Indicators:
    """Condition indicators of one record (units: those of x; energies are ratios).

    Attributes
    ----------
    rms, kurtosis, crest_factor : float
        Of the record with its mean removed (kurtosis 3 for Gaussian noise, 1.5 for a sine).
    mesh_levels : ndarray
        Amplitudes of the mesh harmonics k fe, k = 1, 2, ..., units of x.
    mesh_rms : float
        sqrt(sum of mesh_levels^2 / 2), units of x.
    sideband_ratio : float
        Energy at k fe +- n f1 (1 <= |n| < z1/2) and at the wheel-only k fe +- n f2, over the
        energy of the mesh harmonics.
    wheel_share : float
        Energy of the wheel-only sidebands over all sidebands counted in ``sideband_ratio``.
    pinion_spread, wheel_spread : float
        High-order over low-order sideband energy of each gear (module notes, step 3).
    rahmonic_pinion, rahmonic_wheel, rahmonic_mesh : float
        Power cepstrum at 1/f1, 1/f2 and T_e = 1/fe.
    prominence_pinion, prominence_wheel : float
        Cepstrum at 1/f1 (1/f2) minus the mean of the mesh rahmonics one T_e either side.
    """

    rms: float
    kurtosis: float
    crest_factor: float
    mesh_levels: np.ndarray = field(repr=False)
    mesh_rms: float
    sideband_ratio: float
    wheel_share: float
    pinion_spread: float
    wheel_spread: float
    rahmonic_pinion: float
    rahmonic_wheel: float
    rahmonic_mesh: float
    prominence_pinion: float
    prominence_wheel: float

    def as_dict(self) -> dict[str, Any]:
        """The indicators as plain Python values (lists for arrays), for JSON."""
        return {
            f.name: (getattr(self, f.name).tolist() if f.name == "mesh_levels" else float(getattr(self, f.name)))
            for f in fields(self)
        }


@dataclass(frozen=True)
class Diagnosis:
    """The verdict and the evidence behind it.

    Attributes
    ----------
    verdict : str
        ``"healthy"``, ``"localised defect on the pinion"``, ``"localised defect on the
        wheel"`` or ``"distributed defect"``.
    gear : str or None
        ``"pinion"`` or ``"wheel"`` when the sidebands say which (a uniform defect on all
        teeth does not).
    indicators : Indicators
    ratios : dict or None
        With a baseline: each scalar indicator over the baseline's.
    reasons : tuple of str
        The steps of the rule that led to the verdict, with the numbers.
    """

    verdict: str
    gear: Optional[str]
    indicators: Indicators
    ratios: Optional[dict[str, float]]
    reasons: tuple[str, ...]


def _sideband_energy(f: np.ndarray, S: np.ndarray, carriers: np.ndarray, spacing: float, orders: list[int]) -> float:
    if not orders:
        return 0.0
    step = f[1] - f[0]
    tolerance = max(step, 0.1 * spacing)  # real shafts slip; stay well inside half a spacing
    return float(sum(sideband_amplitudes(f, S, c, spacing, orders, tolerance=tolerance).value.sum() for c in carriers))


def _family(z: int, z_other: int, exclusive: bool) -> list[int]:
    """Sideband orders 1 <= |n| < z/2 of a gear of z teeth (spacing its rotation frequency f);
    ``exclusive`` drops the orders n whose n f is also a multiple of the other shaft's frequency."""
    # f / f_other = z_other / z, so n f is a multiple of f_other exactly when z / gcd divides n.
    step = z // math.gcd(z, z_other)
    orders = [n for n in range(1, (z + 1) // 2) if not (exclusive and n % step == 0)]
    return sorted(orders + [-n for n in orders])


def indicators(x: Any, fs: float, pair: GearPair, speed_rpm: float) -> Indicators:
    """The indicators of :func:`diagnose` without the verdict (same parameters)."""
    x = _validate.float_array("x", x, 1)
    fs = _validate.positive("fs", fs)
    if not isinstance(pair, GearPair):
        raise TypeError(f"pair: expected a GearPair, got {type(pair).__name__}")
    g = gear_frequencies(pair, speed_rpm)
    te, t1, t2 = 1.0 / g.fe, 1.0 / g.f1, 1.0 / g.f2
    needed = 2.0 * (max(t1, t2) + 2.0 * te)
    if x.size / fs < needed:
        raise ValueError(
            f"x: expected at least {needed:.3g} s of signal (two turns of the slower shaft), got {x.size / fs:.3g} s"
        )
    reach = (max(pair.z1, pair.z2) / 2.0) * g.f2  # the widest sideband family around a harmonic
    harmonics = int(min(MAX_HARMONICS, (min(BAND, fs / 2.0) - reach) // g.fe))
    if harmonics < 1:
        raise ValueError(f"fs: {fs} Hz is too low to resolve the sidebands of the mesh frequency {g.fe:.4g} Hz")
    carriers = g.fe * np.arange(1, harmonics + 1)

    waveform = waveform_statistics(x)
    if waveform["rms"] == 0.0:
        raise ValueError("x: expected a varying signal, got a constant")
    d = x - waveform["mean"]
    f, S = power_spectrum(d, fs, window="hann", scaling="spectrum")
    tolerance = max(f[1] - f[0], 0.1 * g.f2)
    carrier_power = np.array([sideband_amplitudes(f, S, c, g.f1, [0], tolerance=tolerance).value[0] for c in carriers])
    carrier_energy = float(carrier_power.sum())

    z1, z2 = pair.z1, pair.z2
    pinion_all = _family(z1, z2, exclusive=False)
    pinion_only = _family(z1, z2, exclusive=True)
    wheel_only = _family(z2, z1, exclusive=True)
    # With no pinion-only orders (z2 a multiple of z1), the pinion family is all its orders.
    pinion_orders = pinion_only or pinion_all
    e_pinion = _sideband_energy(f, S, carriers, g.f1, pinion_orders)
    e_wheel = _sideband_energy(f, S, carriers, g.f2, wheel_only)
    total = e_pinion + e_wheel

    def spread(orders: list[int], z: int, spacing: float) -> float:
        split = z / 7.0
        low = _sideband_energy(f, S, carriers, spacing, [n for n in orders if abs(n) <= split])
        high = _sideband_energy(f, S, carriers, spacing, [n for n in orders if abs(n) > split])
        return high / low if low > 0 else float("nan")

    tau, c = power_cepstrum(d, fs=fs)

    def cep(period: float) -> float:
        return float(rahmonic_amplitudes(tau, c, period, 1).value[0])

    def prominence(period: float) -> float:
        return cep(period) - 0.5 * (cep(period - te) + cep(period + te))

    return Indicators(
        rms=waveform["rms"],
        kurtosis=waveform["kurtosis"],
        crest_factor=waveform["crest"],
        mesh_levels=np.sqrt(2.0 * carrier_power),
        mesh_rms=float(np.sqrt(carrier_energy)),
        sideband_ratio=total / carrier_energy if carrier_energy > 0 else float("nan"),
        wheel_share=e_wheel / total if total > 0 else 0.0,
        pinion_spread=spread(pinion_orders, z1, g.f1),
        wheel_spread=spread(wheel_only, z2, g.f2),
        rahmonic_pinion=cep(t1),
        rahmonic_wheel=cep(t2),
        rahmonic_mesh=cep(te),
        prominence_pinion=prominence(t1),
        prominence_wheel=prominence(t2),
    )


def diagnose(
    x: Any,
    fs: float,
    pair: GearPair = GearPair(),
    speed_rpm: float = 550.0,
    baseline: Union[None, np.ndarray, Indicators] = None,
) -> Diagnosis:
    """Diagnose a gear pair from one record: healthy, localised defect on the pinion or on the
    wheel, or distributed defect (the rule and its thresholds are in the module notes).

    Parameters
    ----------
    x : array_like
        1-D record: transmission error, or acceleration, at least two turns of the wheel.
    fs : float
        Sampling rate, Hz.
    pair : GearPair
        Tooth counts of the pair (default: the paper's 22/44).
    speed_rpm : float
        Pinion speed, rpm.
    baseline : array_like or Indicators, optional
        A healthy record of the same machine, speed, load and sensor (sampled at ``fs``), or
        its :func:`indicators`. Needed to see a distributed defect on all teeth.

    Returns
    -------
    Diagnosis

    Examples
    --------
    >>> import gearcore
    >>> crack = gearcore.simulate(defects=[gearcore.LocalizedDefect("wheel", 5, 0.3)])
    >>> gearcore.diagnose(crack.q, crack.fs, crack.case.pair, crack.case.speed_rpm).verdict
    'localised defect on the wheel'
    """
    ind = indicators(x, fs, pair, speed_rpm)
    base: Optional[Indicators] = None
    if isinstance(baseline, Indicators):
        base = baseline
    elif baseline is not None:
        base = indicators(baseline, fs, pair, speed_rpm)
    ratios = None
    if base is not None:
        ratios = {
            k: (v / base.as_dict()[k] if base.as_dict()[k] != 0 else float("nan"))
            for k, v in ind.as_dict().items()
            if k != "mesh_levels"
        }

    reasons = []
    threshold = SIDEBAND_RATIO if base is None else max(SIDEBAND_RATIO, BASELINE_FACTOR * base.sideband_ratio)
    if ind.sideband_ratio >= threshold:
        reasons.append(
            f"sidebands around the mesh harmonics: {ind.sideband_ratio:.3g} of the mesh energy (>= {threshold:.3g})"
        )
        gear = "wheel" if ind.wheel_share >= WHEEL_SHARE else "pinion"
        reasons.append(
            f"wheel-only sidebands carry {ind.wheel_share:.3g} of the sideband energy "
            f"({'>=' if gear == 'wheel' else '<'} {WHEEL_SHARE}): the {gear}"
        )
        spread = ind.wheel_spread if gear == "wheel" else ind.pinion_spread
        prominence = ind.prominence_wheel if gear == "wheel" else ind.prominence_pinion
        if spread >= SPREAD:
            verdict = LOCALISED_WHEEL if gear == "wheel" else LOCALISED_PINION
            reasons.append(
                f"wide sidebands (spread {spread:.3g} >= {SPREAD}) and a cepstral peak at the {gear}'s "
                f"period {prominence:.3g} above the mesh rahmonics: a sharp, once-per-turn modulation"
            )
        else:
            verdict = DISTRIBUTED
            reasons.append(f"narrow sidebands (spread {spread:.3g} < {SPREAD}): a smooth modulation over several teeth")
        return Diagnosis(verdict, gear, ind, ratios, tuple(reasons))

    reasons.append(f"no sidebands: {ind.sideband_ratio:.3g} of the mesh energy (< {threshold:.3g})")
    if base is None:
        reasons.append("no baseline: a uniform defect on all teeth cannot be told from a healthy gear")
        return Diagnosis(HEALTHY, None, ind, ratios, tuple(reasons))
    rise = ind.mesh_rms / base.mesh_rms
    if rise >= MESH_RISE:
        reasons.append(
            f"mesh harmonics at {rise:.3f} times the baseline (>= {MESH_RISE}): "
            "a uniform loss of stiffness on all teeth"
        )
        return Diagnosis(DISTRIBUTED, None, ind, ratios, tuple(reasons))
    reasons.append(f"mesh harmonics at {rise:.3f} times the baseline (< {MESH_RISE})")
    return Diagnosis(HEALTHY, None, ind, ratios, tuple(reasons))
