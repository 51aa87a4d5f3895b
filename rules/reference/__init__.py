"""The trig-free reference library users can include."""
