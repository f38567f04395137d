"""lucy-kappa: numerical heat conductivity of the Lucy fluid (SPAM) in LAMMPS.

Modules
-------
plugin    register the LUCY plugin's styles into a ``lammps.lammps()`` instance
"""

__version__ = "0.1.0"
