J
rstar.records0.1.0 €€ùÀÁÄ‚*
experiment2	fuzz seed:
plan0123abcd