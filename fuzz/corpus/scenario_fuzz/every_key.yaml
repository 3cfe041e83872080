# daasim scenario: every key with its value; units in brackets.
name: jitter_0020  # run name: output folder out/<name>
description: Jitter study, large distinct target (~8 px), low jitter  # free text
seed: 18198575071975021010  # master seed: sim, jitter, scene and noise streams derive from it
max_frames: 150  # [frames] stop after this many frames (0: whole duration)
engagement_preset: paper1_head_on  # start from a sim preset (paper1_head_on, paper2_head_on, paper3_right_angle); keys below override it
engagement:
  trajectory: encounter  # how the trajectories are defined
  encounter:
    encounter_angle_deg: 180  # [deg] angle between the two tracks: 0 head-on, 90 right angle, 180 overtaking
    ownship_speed_mps: 26  # [m/s] camera aircraft speed
    intruder_speed_mps: 25  # [m/s] intruder speed
    horizontal_miss_m: 12  # [m] horizontal miss distance at CPA (signed: + passes right)
    vertical_miss_m: 8  # [m] intruder above ownship at CPA (signed)
    time_to_cpa_s: 270  # [s] time from the start to the CPA
    ownship_altitude_m: 450  # [m] ownship altitude AMSL at the CPA
    ownship_climb_mps: 0  # [m/s] ownship climb rate (negative: descent)
    intruder_climb_mps: 0  # [m/s] intruder climb rate
    ownship_heading_deg: 60  # [deg] ownship heading, clockwise from north
    cpa_east_m: 0  # [m] ownship east position at the CPA
    cpa_north_m: 0  # [m] ownship north position at the CPA
  ownship_path:
    points:
      []
    turn_rate_deg_s: 10  # [deg/s] turn rate used at waypoints
    max_climb_mps: 3  # [m/s] climb/descent rate limit
    max_accel_mps2: 1  # [m/s^2] speed change limit
    heading_time_constant_s: 0.5  # [s] heading error to turn rate, before the limit
  intruder_path:
    points:
      []
    turn_rate_deg_s: 10  # [deg/s] turn rate used at waypoints
    max_climb_mps: 3  # [m/s] climb/descent rate limit
    max_accel_mps2: 1  # [m/s^2] speed change limit
    heading_time_constant_s: 0.5  # [s] heading error to turn rate, before the limit
  ownship_turbulence:
    enabled: false  # turn turbulence on
    roll_sigma_deg: 1  # [deg] roll disturbance sigma
    pitch_sigma_deg: 0.5  # [deg] pitch disturbance sigma
    yaw_sigma_deg: 0.3  # [deg] yaw disturbance sigma
    time_constant_s: 0.5  # [s] correlation time
  intruder_turbulence:
    enabled: false  # turn turbulence on
    roll_sigma_deg: 1  # [deg] roll disturbance sigma
    pitch_sigma_deg: 0.5  # [deg] pitch disturbance sigma
    yaw_sigma_deg: 0.3  # [deg] yaw disturbance sigma
    time_constant_s: 0.5  # [s] correlation time
  well_clear:
    dmod_m: 1219.2  # [m] distance modifier
    hmd_m: 1219.2  # [m] horizontal miss distance threshold
    vertical_m: 137.16  # [m] vertical threshold
    tau_mod_s: 35  # [s] modified tau threshold
  frame_rate_hz: 15  # [Hz] camera frame rate
  duration_s: 20  # [s] simulated time
  integration_step_s: 0.01  # [s] fixed kinematics step
  tti_window_s: 5  # [s] window of the mean speeds in the time-to-impact estimate
ownship:
  airframe: flamingo  # dimension preset (boomerang, cessna172, flamingo, quadcopter)
  model: ""  # shipped model name or a .glb/.gltf path (empty: the airframe's model; ownship: unused)
intruder:
  airframe: boomerang  # dimension preset (boomerang, cessna172, flamingo, quadcopter)
  model: ""  # shipped model name or a .glb/.gltf path (empty: the airframe's model; ownship: unused)
camera:
  width: 1024  # [px] image width
  height: 768  # [px] image height
  fov_h_deg: 51.4  # [deg] horizontal field of view
  fov_v_deg: 39.5  # [deg] vertical field of view
  mount:
    yaw_deg: 0  # [deg] yaw of the optical axis from body x
    pitch_deg: 0  # [deg] pitch up of the optical axis
    roll_deg: 0  # [deg] roll about the optical axis
    offset_B_m: [0, 0, 0]  # [m] camera centre in the body frame
jitter:
  level: custom  # low 0-1, moderate 1-3, extreme 4-extreme_max_px, custom min_px-max_px
  model: independent  # independent random-direction steps, or vibration plus gust
  extreme_max_px: 8  # [px/frame] upper bound of the extreme band
  min_px: 4  # [px/frame] custom band lower bound
  max_px: 4  # [px/frame] custom band upper bound
  leash_px: 0  # [px] pull back towards the boresight (0: automatic)
  vibration_hz: 4.3  # [Hz] band-limited model: vibration frequency
  gust_time_constant_s: 0.4  # [s] band-limited model: gust correlation time
  roll_max_deg: 0  # [deg] roll jitter amplitude (0: none)
  roll_hz: 1.3  # [Hz] band-limited model: roll oscillation
scene:
  sun:
    azimuth_deg: 135  # [deg] from north towards east
    elevation_deg: 45  # [deg] above the horizon
    irradiance: 0.65  # direct term on a surface facing the sun
    ambient: 0.35  # sky-fill term
  sky:
    horizon_radiance: 0.78  # radiance at the horizon
    zenith_radiance: 0.48  # radiance at the zenith
    horizon_scale_deg: 12  # [deg] elevation scale of the gradient
    sun_glow: 0.25  # brightening around the sun
    sun_glow_width_deg: 8  # [deg] angular width of the glow
    sun_side: 0.08  # broad brightening on the sun's side
  clouds:
    - altitude_m: 1500  # [m] height of the layer plane
      coverage: 0.3  # 0 clear .. 1 overcast
      contrast: 0.2  # relative brightness vs the sky (< 0: dark)
      feature_size_m: 800  # [m] typical cloud size
      softness: 0.15  # edge softness
  terrain:
    enabled: true  # draw terrain
    ground_z_m: 0  # [m] ground height AMSL
    curved_earth: true  # horizon dip sqrt(2h/R)
    earth_radius_m: 6371000  # [m] earth radius
    field_size_m: 250  # [m] typical field side
    mean_albedo: 0.25  # mean ground albedo
    field_contrast: 0.35  # relative spread of field albedos
  atmosphere:
    visibility_km: 20  # [km] meteorological visibility V
    haze: true  # apply haze
  sensor:
    psf_sigma_px: 0.7  # [px] Gaussian optics PSF (0: none)
    exposure: 1  # scales radiance before the gain
    gain_dn: 200  # [DN] DN per unit radiance at exposure 1
    black_level_dn: 4  # [DN] offset
    shot_noise_dn_per_e: 0.02  # [DN/e] conversion gain: shot variance = K signal
    read_noise_dn: 3.5  # [DN] read noise sigma
    prnu_sigma: 0  # fixed-pattern relative gain sigma
    dsnu_sigma_dn: 0  # [DN] fixed-pattern offset sigma
    vignetting: 0  # 0 off, 1 full cos^4 fall-off
    gamma: 1  # out = 255 (x/255)^(1/gamma)
    noise: true  # add shot and read noise
    exposure_time_s: 0  # [s] exposure for motion blur from the camera's rotation (0: none)
    motion_samples: 8  # sub-exposures for motion blur
  target_model:
    point_threshold_px: 2  # [px] projected extent below which the intruder is a point source
    band_ratio: 2  # blend band: threshold .. threshold x ratio
    min_supersample: 4  # mesh supersampling per pixel side
detector:
  algorithms: both  # which detectors run
  cmo:
    length: 5  # [px] structuring element length (odd)
  hmm:
    patch_radius: 2  # [px] transition patch radius: 1, 2 (5x5) or 3
    patch_bias_px: 0.75  # [px/frame] mean motion of each quadrant's patch
    patch_sigma_px: 0  # [px] patch spread (0: radius/2)
    ewma_length: 10  # [frames] L of the test statistic's EWMA
    floor_relative: 1e-06  # posterior floor relative to uniform
  likelihood_file: ""  # HMM likelihood table CSV (empty: the shipped trained table)
  hmm_threshold: 2  # operational threshold on eta
  viterbi:
    beta: 0.75  # memory factor
    nms_radius: 2  # [px] non-maximal suppression radius
  viterbi_threshold: 10  # operational threshold on lambda
eval:
  track_radius_px: 2  # [px] successful tracking radius
  target_radius_min_px: 1  # [px] target pixels: within max(this, projected half-extent) of the truth
  consistent_frames: 10  # [frames] consistent-detection window
  target_value: peak  # P_T in TDSNR/dDSNR: maximum (peak) or mean of the output over the target pixels
output:
  video: false  # MP4 of the frames with overlays
  frames_png: false  # every camera frame as PNG
  maps: false  # 32-bit float TIFF maps of the filter outputs
  plots: true  # PNG plots (python3-matplotlib)
