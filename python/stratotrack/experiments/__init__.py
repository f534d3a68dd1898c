"""Experiments built on the layers below: the paper reproduction, its report, the stratosphere study."""
