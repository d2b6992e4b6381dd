"""Runs and signals on disk: HDF5 files of streamed runs, .npz / .wav / .csv records, and the
directory of a sweep."""

from .hdf5 import StoredRun, read_run
from .records import Recording, read_record, save_npz, save_wav

__all__ = ["Recording", "StoredRun", "read_record", "read_run", "save_npz", "save_wav"]
