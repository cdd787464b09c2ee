"""The paper's disturbance-rejection layer (Section III) above the wbc contact-force core.

balance (III-A), attitude (the superimposed upper-body PD), and the controller that
combines them with a distribution and the torque map of eq. (16).
"""
