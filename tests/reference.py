"""The python-control reference runs' solver settings, one place for every test that
checks the compiled engine against python-control's path.

rtol 1e-10 / atol 1e-13 keep the reference's own error two to three orders below the 1e-6
of peak the tests allow. DOP853 is scipy's integrator for such tolerances: on the batch
tests' loops it reaches the same answer (within 1e-10 of peak of RK45's at these
tolerances) in about a third of RK45's CPU time (6.0 s against 20.4 s for a 5 s two-bump
run; python-control's interconnected RHS is the cost of every evaluation).
"""

REFERENCE = {"rtol": 1e-10, "atol": 1e-13, "method": "DOP853"}
