"""The python-control reference runs' solver settings, one place for every test that
checks the compiled engine against python-control's path.

rtol 1e-10 / atol 1e-13 keep the reference's own error two to three orders below the 1e-6
of peak the tests allow. DOP853 is scipy's integrator for such tolerances: on the batch
tests' loops it reaches the same answer (within 1e-10 of peak of RK45's at these
tolerances) in about a third of RK45's CPU time (6.0 s against 20.4 s for a 5 s two-bump
run; python-control's interconnected RHS is the cost of every evaluation).
"""

REFERENCE = {"rtol": 1e-10, "atol": 1e-13, "method": "DOP853"}

#: The same for a loop with a stiff hardware mode (H-infinity's 560 Hz poles on the
#: variable damper): the step is capped at 1 ms so the reference sees each turn of the
#: clipped command, and LSODA switches to its stiff method. Measured on clipped
#: H-infinity, 0.55 s of a step: 1.8 s of CPU against RK45's 49 s, its error against the
#: compiled engine 2.273e-7 both. Not for every hardware loop: on the hydraulic actuator
#: sampled at 33 ms, or at 1 kHz with delay and integral action, LSODA needs more than
#: the solver's 100,000 steps (test_hardware keeps RK45 there).
HARDWARE_REFERENCE = {"rtol": 1e-10, "atol": 1e-12, "max_step": 1e-3, "method": "LSODA"}
