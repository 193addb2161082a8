"""Utilities for developers of sequence estimators."""
