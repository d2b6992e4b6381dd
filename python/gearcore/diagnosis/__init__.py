"""Gear defect diagnosis in the paper's terms: indicators read from the spectrum and the
cepstrum of one record, and the verdict they support."""

from .verdict import Diagnosis, Indicators, diagnose, indicators

__all__ = ["Diagnosis", "Indicators", "diagnose", "indicators"]
