"""Pictures and Rerun recordings of what the pipeline built and what the robot did."""
