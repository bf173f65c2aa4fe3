"""dtp-course."""
