# Written by apps/fit_human_data.py (drake_biped.human_inspired.human_data).
source: D. A. Winter, "Biomechanics and Motor Control of Human Gait", normal gait
  tables (mean over one stride; participant 1.62 m, 56.7 kg, 1.325 m/s), as packaged
  in mad-lab-fau/BioMAC-Sim-Toolbox data/Walking/Winter_normal.mat (Apache-2.0)
model: package://drake_biped/amber3_human.urdf
output_names: [stance_knee, swing_knee, torso, swing_slope, swing_foot]
alpha:
- [0.1531837442621751, 12.104436105214305, -0.18989731991789066, -2.4962761618395644,
  -0.21877982439197846]
- [0.3896589736145475, 10.712303292782368, -0.18776955603161546, 0.6349273013418175,
  -0.6321593532230071]
- [0.0, 5.513500620550707, 0.0, 0.0, 0.0]
- [-0.1183794585974585, 8.066864941996519, -0.1912540044268503, 1.5711124675978383,
  -0.18610363439918456]
- [0.19782865189313384, 9.044190673466119, -0.8501244327075146, -0.2946867483915601,
  -0.4277821670367695]
rms: [0.008944320025217256, 0.01498035791084134, 0.0, 0.0064042601968351655, 0.03797288731325093]
fitted: [true, true, false, true, true]
step_time: 0.5698
v_hip: 0.8052770751149754
p_hip_plus: -0.19976358251948723
hip_fit_r2: 0.9721461685846151
samples: 26
