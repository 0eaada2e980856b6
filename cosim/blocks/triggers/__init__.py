"""Triggering rules: periodic, send-on-delta, relative threshold, BEETS (paper 002) and the
relative csch rule (paper 000), on one protocol (:mod:`cosim.blocks.triggers.base`)."""
