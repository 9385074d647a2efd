# Humanoid sequence-following tasks: target arm joint angles, in multiples of pi.
# Joints (qpos indices 18..23): right shoulder1, right shoulder2, right elbow,
#                               left shoulder1, left shoulder2, left elbow.
# Every other joint keeps the initial pose (the model's default, torso at 1.3).
# Add your own task by copying an entry, or pass --tasks-file with a file of this format.
left-arm-up:    [3/16, -3/16, -5/8, 5/8, -1/12, -5/8]
right-arm-up:   [-5/8, 1/12, -5/8, -3/16, 3/16, -5/8]
left-arm-out:   [3/16, -3/16, -5/8, 1/4, 3/16, -5/8]
right-arm-out:  [-1/4, -3/16, -5/8, -3/16, 3/16, -5/8]
both-arms-out:  [-1/4, -3/16, -5/8, 1/4, 3/16, -5/8]
both-arms-down: [1/4, -3/16, -5/8, -1/4, 3/16, -5/8]
