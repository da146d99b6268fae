# The campaigns on the daemon play their noise at the rig's pace (lockstep waits for each answer
# but keeps the period): the shipped configuration's default 180 s of noise alone takes 3 minutes.
set(RIGDRIVE_TEST_TIMEOUT 900)
