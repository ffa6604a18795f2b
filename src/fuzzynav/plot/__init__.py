"""All of fuzzynav's matplotlib code.

Plot functions take data and an optional ``ax`` and return their artists; nothing
outside this package (and the animation / CLI layers) imports matplotlib.

Modules
-------
run
    The paper's run figures: path graphs (Figs. 7, 9, 11) and wheel speeds with the
    obstacle-avoidance intervals (Figs. 8, 10, 12).
"""
