# Parameters of the joint controller node (worm_control controller), with their defaults:
# the hardware gains of thesis §6 (servo mode, 50 Hz). Gains are a scalar (every joint) or a
# list with one value per joint in robot order.
# ros2 run worm_control controller --ros-args -r __ns:=/worm --params-file config/controller.yaml
/**/controller:            # any namespace (a bare "controller" would match only /controller)
  ros__parameters:
    law: pd                 # pd, pid, fpid or smc
    mode: servo             # servo (position targets θd + u) or torque (efforts, sim only)
    rate: 50.0              # control and joint_commands rate [Hz]
    kp: 0.7                 # K_p
    kd: 0.009               # K_d (K_v of PD)
    ki: 1.0                 # K_i (pid, fpid)
    lam: 0.8                # fpid integral order λ
    mu: 0.4                 # fpid derivative order μ
    beta: 5.0               # smc sliding-surface slope β [1/s]
    ks: 0.1                 # smc switching gain K_s
    boundary: 0.01          # smc boundary layer ξ (0 = sign)
    memory: 1000            # fpid Grünwald–Letnikov memory [samples]
    output_limit: 0.0       # |u| limit [rad in servo, N·m in torque]; 0 = none
    integral_limit: 0.0     # |integral term| limit (pid, fpid); 0 = none
    stale_timeout: 0.5      # joint_states older than this [s] hold the last command
    use_model: true         # smc in torque mode: τ_eq from the chain model
    # joint_names: [...]    # read-only; default: worm_description.robot (joint_1 at the head)
