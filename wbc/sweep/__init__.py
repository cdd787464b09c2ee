"""Push-recovery envelope sweep: per variant and push direction, the largest recoverable
impulse by bisection, the LIPM capture-point bound, a resumable run cache, local or Ray.

See docs/sweep.md.
"""
