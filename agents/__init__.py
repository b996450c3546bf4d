"""Learning algorithms of the thesis: C-DSAC (``agents.cdsac``) and the ensembles (``agents.ensembles``)."""
