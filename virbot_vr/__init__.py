"""virbot-vr: the ViRbot human/robot interface, rebuilt in Python.

Conceptual Dependency (CD) structures are the common currency: speech, gestures and the
simulation all become CDs; scripts and the CLIPS planner reason over them.
"""

__version__ = "0.1.0"
