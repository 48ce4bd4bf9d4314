// Chapter-3 reproduction notes (bullet items, no heading), included by paper/paper.typ.
- *Ch. 3 open choices relied on (data/experiments/ch3.toml).* Plant step 0.01 s. Step runs last
  30 s and the sequence run 300 s (5 × 60 s). No generation-rate constraint. PI: printed Ki = −0.3,
  −0.2, −0.4, Kp = 0, Ts = 0.01 s. Laguerre MPC: printed a = 0.3, N = 4, decentralised on the
  local models (3.14)–(3.17), velocity form, Ts = 0.1 s (≥ 10 samples per period of the 5.91 rad/s
  mode), Np = 61 (two periods of the slowest oscillatory mode), q = r#sub[w] = 1. Classical MPC
  (reference): the same, with Nc = 4. The ACE uses the published β (ace_bias = "published").
- *Ch. 3 definition, F#sub[B], F#sub[C], σ.* They are measured on Δf: F#sub[B] is the first peak
  of the deviation and F#sub[C] the next peak of the same sign (`lfc.metrics.peaks`), and σ is the
  sample standard deviation (ddof 1) over the whole 30 s run. Principle: dimensional consistency
  with the thesis's own formulas. POR adds F#sub[B] to F#sub[A] = 50 Hz, and Cp's ±0.5 limits are
  Hz in the prose ("acceptable peak about 1 Hz"). The alternative follows the prose "measured in
  fluctuation of ΔP#sub[m]": the same quantities on ΔP#sub[m] − ΔP#sub[L]. Both are tabulated.
- *Ch. 3 definition, Tr, Tp, Ts.* MATLAB `stepinfo` definitions (10–90 % rise, time of the largest
  |y − y#sub[0]|, 2 % settling band) applied to the ΔP#sub[m] step 0 → ΔP#sub[L]. Principle: a rise
  time needs a signal that moves from one level to another, and Δf returns to 0. Alternative on Δf
  (`lfc.study.ch3.regulation_timing`): Tp is the first-peak time, Tr runs from 10 % to 90 % of the first
  peak (the one 10–90 % rise time of the package, interpolated between samples), and Ts uses a 2 % band around the largest |Δf|.
- *Ch. 3 definition, POR, DR, Cp.* POR = 1 + F#sub[B]/F#sub[A], DR = F#sub[C]/F#sub[B] (0 if there
  is no second peak), and Cp = (USL − LSL)/(6σ). The thesis's apparent 2/(6σ) is also reported.
- *Ch. 3 definition, the 0.005 pu crossing.* e = ΔP#sub[m] − ΔP#sub[L], the deviation from the load
  that integral control must meet. Primary reading: in an area whose load changed at the start of
  the period, the excursion sign(change)·e past the new level; in other areas |e|. Principle: the
  gap that the step itself opens is caused by the disturbance, not the controller. Alternatives:
  |e|, and |ΔP#sub[m]|. A crossing is an upward passage through 0.005 pu, counted per area and per
  60 s period. "PI crosses at the 2nd–5th" is tested as: the set of periods in which any area
  crosses is exactly {2, 3, 4, 5}.
- *Ch. 3 definition, CPU time.* The wall time of `lfc.simulate`. The PI is called 10 times as
  often as the MPC (sample time 0.01 s against 0.1 s).
- *Ch. 3 sensitivity.* Np is rescaled as ceil(6.1 s / T#sub[s]) when T#sub[s] is swept, following
  the same ch3.toml principle.
- *Erratum (Sec. 3.5, controllability).* "The rank of each area's state matrix is 4 ... therefore
  the system can be fully controllable". rank(A) is not a controllability test. Each local
  (A#sub[i], B#sub[i]) is controllable, but the interconnected system driven by ΔP#sub[c] has
  controllability rank 11 of 12, because Σ ΔP#sub[tie,i] is invariant (the interconnected A is
  singular for the same reason).
- *Erratum (Sec. 3.5, 1.6 Hz).* "Frequency deviation ... decay in the point of 1.6 Hz" is a
  deviation of −1.64 Hz (analytic −ΣΔP#sub[L]/Σβ#sub[i]), not a frequency.
- *Erratum (Sec. 3.5a, signal).* "The process is measured in fluctuation of ΔP#sub[m]" conflicts
  with POR = 1 + F#sub[B]/50 Hz and with limits in Hz. The printed F#sub[B] (0.38–1.21) are also
  large for pu fluctuations of ΔP#sub[m] after a 0.6 pu step: compare the alternative
  (ΔP#sub[m] − ΔP#sub[L]) columns of the comparison tables.
- *Erratum (Sec. 3.5c, tables against prose).* The thesis's own tables do not support "PI has the
  rise and peak time faster ... but late to reach the steady state": the printed PI Ts is 0.
  They do not support "small POR and high DR" in every area either: POR in 2 of 3 areas, DR only
  in area 2.
