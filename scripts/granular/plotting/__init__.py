"""Figures of the paper, one module per family: ``eos`` (Fig. 1), ``cooling`` (Fig. 2),
``conduction`` (Figs. 3-4), ``leidenfrost`` (Figs. 5-7), ``error_time`` (error against run time).
``style`` holds the shared look and atomic saving."""
