"""The proprioceptive student: its input spec, teacher rollouts, history windows, the network, BC and DAgger."""
