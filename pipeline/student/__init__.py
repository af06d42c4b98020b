"""The proprioceptive student: teacher rollouts, history windows, the network, BC and DAgger training."""
