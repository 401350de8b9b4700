J
rstar.records0.1.0 €€ùÀÁÄ‚*
experiment0u	sezd:fe z
plan0123acÿÿÿÿÿÿÿÿÿÿÿÿÿÿt/12 ô2rstartimeoutdeadline r›œ—š›İøÒ	A‚*B
w=3/rect/12