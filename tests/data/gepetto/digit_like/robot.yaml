closed_loop: [['closedloop1_B', 'closedloop1_A'], ['closedloop2_B', 'closedloop2_A'], ['closedloop3_B', 'closedloop3_A']]
type: ['6d', '6d', '6d']
name_mot: ['motor_hip_x', 'motor_hip_y', 'motor_hip_z', 'motor_knee', 'motor_shin1', 'motor_shin2']
