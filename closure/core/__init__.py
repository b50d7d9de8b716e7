"""The geometric decision of Li, Liu and Cai: friction cones, the point test, the 3-D reduction,
degenerate cases, certificates."""
