"""Bringing the landing graph up, and the commands that measure it."""
