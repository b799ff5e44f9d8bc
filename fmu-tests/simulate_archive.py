"""`python simulate_archive.py FMU INPUT.npy|- STOP RESULT.npy`: fmpy.simulate_fmu of FMU with
the input table (a structured array, or none), steps and output points of 2.5 ms to STOP, the
result saved. test_old_readers.py runs it under two fmpy versions; only numpy and fmpy here."""
import sys

import fmpy
import numpy as np

H = 0.0025

if __name__ == "__main__":
    fmu, table, stop, out = sys.argv[1:]
    inputs = None if table == "-" else np.load(table)
    result = fmpy.simulate_fmu(fmu, stop_time=float(stop), step_size=H, output_interval=H, input=inputs,
                               fmi_call_logger=None)
    np.save(out, result)
    print(fmpy.__version__)
