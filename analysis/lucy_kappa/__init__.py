"""lucy-kappa: numerical heat conductivity of the Lucy fluid (SPAM) in LAMMPS.

The package runs the decks of inputs/ and turns their output folders into kappa
(inputs/kappa.in, the 4(N x M) strips) and eta and the Green-Kubo kappa
(inputs/fluid.in, the periodic fluid); the README says how.  Each module's
docstring says what it does (``python3 -m pydoc lucy_kappa`` lists the modules,
so that no list here can fall behind them); the command line is ``lucy-kappa``
(lucy_kappa.cli).
"""

__version__ = "0.1.0"
