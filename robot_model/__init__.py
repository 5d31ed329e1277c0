"""The simulated AmigoBot: kinematics, encoders, sonars and collisions (numpy, no cocotb)."""
