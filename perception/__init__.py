"""Perception: leaf detection and pose (`perception.leaf`) and infant reaching recognition."""
