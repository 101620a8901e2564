"""Headless runs that reproduce the dissertation's tables and measure the twin's speed."""
