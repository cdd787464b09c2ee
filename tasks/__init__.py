"""The paper's disturbance-rejection layer (Section III) above the wbc contact-force core.

The controller (controller.py) runs one tick for every phase (tick.py, support.py): the
balance law (balance.py, cop_region.py, III-A), the superimposed attitude PD
(attitude.py), the stepping controller (stepping.py, step_choice.py, swing.py,
swing_leg.py, III-B) and the trigger (trigger.py, III-C), over a distribution and the
torques of eq. (16).
"""
