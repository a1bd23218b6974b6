# The paper's comparison numbers, transcribed once (Zhao et al., Drones 2024, 8(11), 628; text in
# ../shared/seeds/000_db10d7ee987e0c4e.txt). Everything downstream (the summary table's "paper"
# column, the claims check of the report) reads them from here; no other file repeats them.
#
# An improvement is the paper's "improvement of TD3 over PD" in percent. Every metric is an error
# or a roughness (lower is better), so we read it as the relative reduction 100 (PD - TD3) / PD.
# The paper does not print its formula.
paper: >-
  Zhao, Y. et al. A Vision-Based End-to-End Reinforcement Learning Framework for Drone Target
  Tracking. Drones 2024, 8(11), 628. https://doi.org/10.3390/drones8110628

# The paper's four trajectories, in the order of Figures 13-16; the averages below are over these.
trajectories: [triangular, square, sawtooth, square_wave]

# Section 4.3.3, "Quantitative Analysis of Four Trajectory Types", bullets (1) and (2): for each
# metric the smallest and largest improvement over the four trajectories (with the trajectory
# each belongs to) and the average improvement.
metrics:
  Xdif:
    source: Section 4.3.3 (1)
    min: {percent: 9.89, trajectory: sawtooth}
    max: {percent: 34.35, trajectory: square_wave}
    average: 20.20
    quote: >-
      X-axis direction: The TD3 controller outperforms the PD controller in all trajectories. The
      improvement ranges from a minimum of 9.89% (Figure 15) for the sawtooth trajectory to a
      maximum of 34.35% (Figure 16) for the square wave trajectory, with an average improvement
      of 20.20%.
  Ydif:
    source: Section 4.3.3 (1)
    min: {percent: 18.85, trajectory: square}
    max: {percent: 45.36, trajectory: sawtooth}
    average: 32.08
    quote: >-
      Y-axis direction: The TD3 similarly demonstrates advantages. The improvement ranges from
      18.85% (Figure 14) for the square trajectory to 45.36% (Figure 15) for the sawtooth
      trajectory, with an average improvement of 32.08%.
  Zdif:
    source: Section 4.3.3 (1)
    min: {percent: 45.38, trajectory: square_wave}
    max: {percent: 70.38, trajectory: triangular}
    average: 59.22
    quote: >-
      Z-axis direction (altitude control): The TD3 shows the most significant improvement. The
      minimum improvement is 45.38% (Figure 16) for the square wave trajectory, while the maximum
      is 70.38% (Figure 13) for the triangular trajectory, with an average improvement of 59.22%.
  JvX:
    source: Section 4.3.3 (2)
    min: {percent: 8.42, trajectory: square_wave}
    max: {percent: 36.01, trajectory: triangular}
    average: 21.82
    quote: >-
      X-axis velocity jitter (JvX): The TD3 reduces velocity jitter in all trajectories. The
      minimum improvement is 8.42% (Figure 16) for the square wave trajectory, while the maximum
      is 36.01% (Figure 13) for the triangular trajectory, with an average improvement of 21.82%.
  JrmsX:
    source: Section 4.3.3 (2)
    min: {percent: 23.67, trajectory: square}
    max: {percent: 60.64, trajectory: sawtooth}
    average: 38.82
    quote: >-
      X-axis jerk (JRMSX): The TD3 also improves jerk. The minimum improvement is 23.67%
      (Figure 14) for the square trajectory, while the maximum is 60.64% (Figure 15) for the
      sawtooth trajectory, with an average improvement of 38.82%.
  JvY:
    source: Section 4.3.3 (2)
    min: {percent: 16.73, trajectory: square_wave}
    max: {percent: 37.70, trajectory: sawtooth}
    average: 27.90
    quote: >-
      Y-axis velocity jitter (JvY): The TD3 similarly reduces velocity jitter in the Y-axis
      direction. The minimum improvement is 16.73% (Figure 16) for the square wave trajectory,
      while the maximum is 37.70% (Figure 15) for the sawtooth trajectory, with an average
      improvement of 27.90%.
  JrmsY:
    source: Section 4.3.3 (2)
    min: {percent: 20.53, trajectory: square_wave}
    max: {percent: 50.08, trajectory: sawtooth}
    average: 36.26
    quote: >-
      Y-axis jerk (JRMSY): The TD3 also shows improvement in reducing Y-axis jerk. The minimum
      improvement is 20.53% (Figure 16) for the square wave trajectory, while the maximum is
      50.08% (Figure 15) for the sawtooth trajectory, with an average improvement of 36.26%.

# Further per-trajectory improvements the paper states in Section 4.3.3 "(3) Comprehensive
# Analysis", beyond the minima and maxima above; `claim` names the claim below that quotes the
# sentence.
stated:
  - {metric: Ydif, trajectory: square_wave, percent: 35.52, claim: square-wave-occlusion}
  - {metric: Zdif, trajectory: square, percent: 66.10, claim: square-altitude}

# The claims the report checks, each with its source sentence. Besides these, every metric above
# is one claim (its quote; checks: the min, max and average improvement). A claim is a list of
# checks; its verdict is "holds" when every check holds, "does not hold" when none does, and
# "partly" otherwise (src/vtd3/analysis/claims.py). Check kinds:
#   better_everywhere   TD3's value is below PD's on every trajectory, for every metric listed
#   improvement         the max / min / mean improvement over the listed metrics (on `trajectory`
#                       when given, else over the four trajectories) reaches the paper's number.
#                       The paper's number is looked up in `metrics` and `stated`; `percent` is
#                       given only where the sentence prints a number those tables disagree with.
#   largest_metric      `metric` improves more than every other metric in `among` (on
#                       `trajectory`, or on average over the trajectories)
#   largest_trajectory  `metric` improves more on `trajectory` than on any other trajectory
claims:
  - id: abstract-outperforms
    source: Abstract
    quote: >-
      The experimental results indicate that our proposed VTD3 reinforcement learning algorithm
      substantially outperforms conventional PD controllers in drone target tracking applications.
    checks:
      - {kind: better_everywhere, metrics: [Xdif, Ydif, Zdif, JvX, JrmsX, JvY, JrmsY]}
  - id: abstract-xy-error
    source: Abstract
    quote: >-
      Across various target trajectories, the VTD3 algorithm demonstrates a significant reduction
      in average tracking errors along the X-axis and Y-axis of up to 34.35 % and 45.36 %,
      respectively.
    checks:
      - {kind: improvement, metrics: [Xdif], aggregate: max}
      - {kind: improvement, metrics: [Ydif], aggregate: max}
  - id: abstract-altitude
    source: Abstract
    quote: >-
      Additionally, it achieves a notable improvement of up to 66.10 % in altitude control
      precision.
    note: >-
      Section 4.3.3 and the Conclusions give the largest altitude improvement as 70.38 %
      (triangular); 66.10 % is the square trajectory's. The abstract's number is checked as printed.
    checks:
      - {kind: improvement, metrics: [Zdif], aggregate: max, percent: 66.10}
  - id: abstract-smoothness
    source: Abstract
    quote: >-
      In terms of motion smoothness, the VTD3 algorithm markedly enhances performance metrics,
      with improvements of up to 37.70 % in jitter and 60.64 % in Jerk RMS.
    checks:
      - {kind: improvement, metrics: [JvX, JvY], aggregate: max}
      - {kind: improvement, metrics: [JrmsX, JrmsY], aggregate: max}
  - id: fig12-accuracy
    source: Section 4.3.3
    quote: >-
      It indicates that the TD3 controller exhibits superior tracking accuracy relative to the PD
      controller. The temporal variations in altitude along the Z-axis underscore a notable
      enhancement in altitude stability when utilizing the TD3 controller.
    checks:
      - {kind: better_everywhere, metrics: [Xdif, Ydif, Zdif]}
  - id: all-metrics
    source: Section 4.3.3 (3)
    quote: >-
      The TD3 controller outperforms the PD controller in all evaluation metrics, demonstrating
      significant advantages in complex trajectory tracking tasks.
    checks:
      - {kind: better_everywhere, metrics: [Xdif, Ydif, Zdif, JvX, JrmsX, JvY, JrmsY]}
  - id: altitude-largest
    source: Section 4.3.3 (3)
    quote: >-
      Altitude control (Z-axis) shows the most substantial improvement, with an average of
      59.22%, which is crucial for maintaining a stable tracking perspective.
    checks:
      - {kind: largest_metric, metric: Zdif, among: [Xdif, Ydif, Zdif, JvX, JrmsX, JvY, JrmsY]}
      - {kind: improvement, metrics: [Zdif], aggregate: mean}
  - id: jitter-y
    source: Section 4.3.3 (3)
    quote: >-
      The reduction in velocity jitter is also notable, especially in the Y-axis direction, with
      an average improvement of 27.90%, contributing to enhanced flight stability and energy
      efficiency.
    checks:
      - {kind: largest_metric, metric: JvY, among: [JvX, JvY]}
      - {kind: improvement, metrics: [JvY], aggregate: mean}
  - id: square-wave-occlusion
    source: Section 4.3.3 (3)
    quote: >-
      In the square wave trajectory, which includes target occlusion scenarios, the TD3 maintains
      significant performance advantages, particularly in XY-plane tracking accuracy (a 34.35% and
      35.52% improvement, respectively), demonstrating strong robustness and adaptability.
    checks:
      - {kind: improvement, metrics: [Xdif], trajectory: square_wave}
      - {kind: improvement, metrics: [Ydif], trajectory: square_wave}
  - id: sawtooth-best
    source: Section 4.3.3 (3)
    quote: >-
      In the sawtooth trajectory, the TD3 performs best in Y-axis tracking accuracy and X-axis
      velocity jerk reduction, with improvements of 45.36% and 60.64%, respectively, indicating
      its superior handling of frequent direction changes.
    checks:
      - {kind: largest_trajectory, metric: Ydif, trajectory: sawtooth}
      - {kind: largest_trajectory, metric: JrmsX, trajectory: sawtooth}
      - {kind: improvement, metrics: [Ydif], trajectory: sawtooth}
      - {kind: improvement, metrics: [JrmsX], trajectory: sawtooth}
  - id: square-altitude
    source: Section 4.3.3 (3)
    quote: >-
      For the square trajectory, the TD3 shows the greatest improvement in Z-axis control
      (66.10%), suggesting its particular effectiveness in scenarios requiring stable altitude
      maintenance.
    checks:
      - {kind: largest_metric, metric: Zdif, trajectory: square,
         among: [Xdif, Ydif, Zdif, JvX, JrmsX, JvY, JrmsY]}
      - {kind: improvement, metrics: [Zdif], trajectory: square}
