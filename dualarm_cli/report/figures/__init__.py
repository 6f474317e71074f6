"""Figures of the stages, drawing only: each is a pure function of its arrays."""
