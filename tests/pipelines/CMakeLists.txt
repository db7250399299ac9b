# The CLI's contract on bad input: one line on stderr naming the problem, exit code 2.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.sh)
set(D ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(CLI $<TARGET_FILE:eigengrasp>)

function(cli_test name code regex)
  add_test(NAME cli.${name} COMMAND ${EXPECT} ${code} ${regex} -- ${CLI} ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 90 ENVIRONMENT "EIGENGRASP_DATASETS=${PROJECT_SOURCE_DIR}/datasets;EIGENGRASP_CACHE=${CMAKE_BINARY_DIR}/test_cache")
endfunction()

# cli_test_needs(name path code regex args...): the same, skipped (one line) when `path` (third-party data
# outside the repository) is missing.
function(cli_test_needs name needs code regex)
  add_test(NAME cli.${name} COMMAND ${EXPECT} ${code} ${regex} --needs ${needs} -- ${CLI} ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 90 SKIP_RETURN_CODE 77 ENVIRONMENT "EIGENGRASP_DATASETS=${PROJECT_SOURCE_DIR}/datasets;EIGENGRASP_CACHE=${CMAKE_BINARY_DIR}/test_cache")
endfunction()

cli_test(help 0 "." --help)
cli_test(hand_info_every_hand_human20 0 "." hand info human20)
cli_test(hand_info_monkey20 0 "." hand info monkey20 --json)
cli_test(hand_info_shadow 0 "." hand info shadow)
cli_test(hand_info_barrett 0 "." hand info barrett)
cli_test(hand_info_panda 0 "." hand info panda_gripper)
cli_test(hand_render 0 "." hand render human20 --amplitudes 1,0.5 --size 64 --out ${CMAKE_CURRENT_BINARY_DIR}/hand.png)
cli_test(pca 0 "." pca ${D}/postures.csv --components 2 --out ${CMAKE_CURRENT_BINARY_DIR}/eigen.yaml)
cli_test(autograsp 0 "." autograsp --hand human20 --object mug --approach 0,1,0 --amplitudes=-2,0 --size 64
         --out ${CMAKE_CURRENT_BINARY_DIR}/grasp.png --json ${CMAKE_CURRENT_BINARY_DIR}/grasp.json)

cli_test(no_subcommand 2 "subcommand" )
cli_test(unknown_hand 2 "nosuchhand.*no such hand" hand info nosuchhand)
cli_test(missing_hand_file 2 "/no/such/hand.yaml" hand info /no/such/hand.yaml)
cli_test(malformed_hand_yaml 2 "malformed_hand.yaml.*malformed YAML" hand info ${D}/malformed_hand.yaml)
cli_test(malformed_urdf 2 "malformed.urdf.*malformed URDF" hand info ${D}/urdf_hand.yaml)
cli_test(malformed_mjcf 2 "malformed_mjcf.xml.*MuJoCo could not load" hand info ${D}/mjcf_hand.yaml)
cli_test(unknown_joint 2 "unknown_joint_hand.yaml.*unknown joint 'wrist_flex'" hand info ${D}/unknown_joint_hand.yaml)
cli_test(basis_size 2 "bad_basis_hand.yaml.*has 3 values, the hand has 20 posture joints" hand info ${D}/bad_basis_hand.yaml)
cli_test(wrong_amplitude_count 2 "has 2 eigengrasps, got 3" hand render human20 --amplitudes 1,2,3 --out /tmp/x.png)
cli_test(nan_amplitude 2 "amplitude 1 is not finite" hand render human20 --amplitudes nan,0 --out /tmp/x.png)
cli_test(amplitude_out_of_range 2 "outside" hand render human20 --amplitudes 99,0 --out /tmp/x.png)
cli_test(missing_mesh 2 "/no/mesh.obj.*no such mesh" mesh /no/mesh.obj)
cli_test(malformed_mesh 2 "bad_mesh.obj" mesh ${D}/bad_mesh.obj)
cli_test(missing_object 2 "nosuchobject.*no such object" autograsp --object nosuchobject --out none)
cli_test(nan_postures 2 "nan_postures.csv.*line 3.*not finite" pca ${D}/nan_postures.csv)
cli_test(too_many_components 2 "components must be in" pca ${D}/postures.csv --components 9)
cli_test(starts_in_collision 1 "." autograsp --hand human20 --object mug --approach 0,1,0 --out ${CMAKE_CURRENT_BINARY_DIR}/collision.png)
cli_test(bad_standoff 2 "standoff" autograsp --standoff -1 --out none)
cli_test(zero_approach 2 "approach" autograsp --approach 0,0,0 --out none)
cli_test(unwritable_png 2 "/no/dir/x.png" hand render human20 --out /no/dir/x.png)

# eigengrasp plan
# Searches that must succeed run one seeded chain under a step limit: the same verdict on a slow machine.
cli_test(plan 0 "." plan --hand human20 --object mug --threads 1 --seed 1 --max-steps 200000 --budget 300s --max-grasps 2 --target a1=0:0.5 --target roll=1.2:0.5
         --out ${CMAKE_CURRENT_BINARY_DIR}/grasps.json --render ${CMAKE_CURRENT_BINARY_DIR}/plan.png --moveit ${CMAKE_CURRENT_BINARY_DIR}/grasps.moveit.json)
cli_test(plan_target_posture 0 "." plan --hand human20 --object soup_can --threads 1 --seed 1 --max-steps 200000 --budget 300s --max-grasps 1
         --target-posture ${D}/posture.yaml --confidence 0.8 --out ${CMAKE_CURRENT_BINARY_DIR}/grasps_posture.json)
# --for-physics: the simulation's μ on every contact, ε ≥ 0.05, a squeeze on every grasp (checked in the file).
add_test(NAME cli.plan_for_physics COMMAND bash -c
  "${CLI} plan --hand barrett --object soup_can --for-physics --threads 1 --seed 2 --max-steps 40000 --budget 300s --max-grasps 2 \
     --out ${CMAKE_CURRENT_BINARY_DIR}/grasps_physics.json > /dev/null && \
   python3 -c \"import json, sys; g = json.load(open(sys.argv[1]))['grasps']; assert g, 'no grasp'; \
assert all(c['mu'] == 0.6 for x in g for c in x['contacts']), 'mu'; assert all(x['epsilon'] >= 0.05 for x in g), 'epsilon'; \
assert all('squeeze' in x for x in g), 'squeeze'; print('ok', len(g))\" ${CMAKE_CURRENT_BINARY_DIR}/grasps_physics.json")
set_tests_properties(cli.plan_for_physics PROPERTIES PASS_REGULAR_EXPRESSION "^ok [12]")
# --validate force: every grasp kept holds when `simulate` replays it from the file (with the squeeze the
# filter's search may have given it).
add_test(NAME cli.plan_validate_then_simulate COMMAND bash -c
  "${CLI} plan --hand human20 --object mug --for-physics --validate force --threads 1 --seed 2 --max-steps 6000 --budget 300s --max-grasps 3 \
     --out ${CMAKE_CURRENT_BINARY_DIR}/grasps_validated.json > /dev/null && \
   ${CLI} simulate --grasps ${CMAKE_CURRENT_BINARY_DIR}/grasps_validated.json --hand human20 --object mug --out ${CMAKE_CURRENT_BINARY_DIR}/sim_validated.json > /dev/null 2>&1 && \
   python3 -c \"import json, sys; s = json.load(open(sys.argv[1]))['summary']; assert s['simulated'] > 0 and s['held'] == s['simulated'], s; print('ok', s['held'])\" \
     ${CMAKE_CURRENT_BINARY_DIR}/sim_validated.json")
set_tests_properties(cli.plan_validate_then_simulate PROPERTIES PASS_REGULAR_EXPRESSION "^ok [1-9]")
cli_test(plan_bad_validate 2 "--validate.*'sideways' is not force or tabletop" plan --validate sideways --budget 100ms --out none.json)
cli_test(plan_unknown_variable 2 "unknown variable 'wrist'" plan --target wrist=0:0.5 --budget 100ms --out none.json)
cli_test(plan_sigma_out_of_range 2 "confidence .* outside \\[0, 1\\]" plan --target a1=0:1.5 --budget 100ms --out none.json)
cli_test(plan_target_out_of_range 2 "target a1: value 99" plan --target a1=99:0.5 --budget 100ms --out none.json)
cli_test(plan_bad_target_syntax 2 "not name=value:confidence" plan --target a1 --budget 100ms --out none.json)
cli_test(plan_open_mesh 2 "open" plan --object ${D}/open_box.obj --budget 100ms --out none.json)
cli_test(plan_empty_mesh 2 "empty.obj.*no triangles" plan --object ${D}/empty.obj --budget 100ms --out none.json)
cli_test(plan_bad_budget 2 "--budget" plan --budget soon --out none.json)
cli_test(plan_unknown_param 2 "unknown parameter 'T9'" plan --param T9=1 --budget 100ms --out none.json)
cli_test(plan_unknown_energy 2 "unknown energy" plan --energy magic --budget 100ms --out none.json)
cli_test(plan_posture_unknown_joint 2 "unknown joint 'elbow'" plan --target-posture ${D}/bad_posture.yaml --budget 100ms --out none.json)
cli_test(plan_unreachable 1 "." plan --object ${D}/huge_box.obj --max-steps 2000 --budget 300s --out ${CMAKE_CURRENT_BINARY_DIR}/none.json)
cli_test(plan_negative_steps 2 "--max-steps" plan --max-steps -5 --budget 100ms --out none.json)
# README's plan → reach example, exactly as written there.
add_test(NAME cli.readme_plan_then_reach COMMAND bash -c
  "cd ${CMAKE_CURRENT_BINARY_DIR} && ${CLI} plan --hand human20 --object mug --max-grasps 20 --seed 1 --budget 60s --out readme_grasps.json > /dev/null && \
   ${CLI} reach --scene ${PROJECT_SOURCE_DIR}/datasets/scenes/reach_mug.yaml --grasps readme_grasps.json --out readme_trajectory.json 2>&1")
set_tests_properties(cli.readme_plan_then_reach PROPERTIES TIMEOUT 180 PASS_REGULAR_EXPRESSION "reached grasp 0 "
                     ENVIRONMENT "EIGENGRASP_DATASETS=${PROJECT_SOURCE_DIR}/datasets")

# eigengrasp online
cli_test(online_replay 0 "." online --object mug --replay ${D}/trace.jsonl --budget 5s --max-grasps 1)
cli_test(online_missing_trace 2 "/no/trace.jsonl.*no such trace" online --replay /no/trace.jsonl)
cli_test(online_udp_and_replay 2 "not both" online --udp 47999 --replay ${D}/trace.jsonl)
cli_test(online_bad_budget 2 "--budget" online --budget never --replay ${D}/trace.jsonl)

# eigengrasp experiment: the outputs exist and hold every trial (9 objects × 12 σ levels, 64 targets)
set(EXP ${CMAKE_CURRENT_BINARY_DIR}/exp)
add_test(NAME cli.experiment_monkey COMMAND bash -c
  "rm -rf ${EXP}_m && ${CLI} experiment monkey --trials 1 --budget 200ms --out ${EXP}_m > /dev/null 2>&1 && \
   test $(wc -l < ${EXP}_m/trials.csv) -eq 109 && test -s ${EXP}_m/fig3.png && test -s ${EXP}_m/times.png && \
   grep -q 'fig3.png' ${EXP}_m/index.html && ls ${EXP}_m/img/*_planned.png > /dev/null && echo ok")
add_test(NAME cli.experiment_human COMMAND bash -c
  "rm -rf ${EXP}_h && ${CLI} experiment human --budget 1s --out ${EXP}_h > /dev/null 2>&1 && \
   test $(wc -l < ${EXP}_h/trials.csv) -eq 65 && test -s ${EXP}_h/times.png && grep -q '64 planned trials' ${EXP}_h/index.html && grep -q 'answers' ${EXP}_h/trials.csv && echo ok")
set_tests_properties(cli.experiment_monkey cli.experiment_human PROPERTIES TIMEOUT 240 PASS_REGULAR_EXPRESSION "^ok"
                     ENVIRONMENT "EIGENGRASP_DATASETS=${PROJECT_SOURCE_DIR}/datasets")
# The same seed and a step limit: the same trials (every column but the time) on 1 and 3 threads.
add_test(NAME cli.experiment_is_deterministic_across_threads COMMAND bash -c
  "rm -rf ${EXP}_d1 ${EXP}_d3 && ${CLI} experiment monkey --trials 1 --max-steps 1500 --budget 60s --threads 1 --out ${EXP}_d1 > /dev/null 2>&1 && \
   ${CLI} experiment monkey --trials 1 --max-steps 1500 --budget 60s --threads 3 --out ${EXP}_d3 > /dev/null 2>&1 && \
   diff <(cut -d, -f1-8,10- ${EXP}_d1/trials.csv) <(cut -d, -f1-8,10- ${EXP}_d3/trials.csv) && test $(wc -l < ${EXP}_d1/trials.csv) -eq 109 && echo ok")
set_tests_properties(cli.experiment_is_deterministic_across_threads PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "^ok"
                     ENVIRONMENT "EIGENGRASP_DATASETS=${PROJECT_SOURCE_DIR}/datasets")
cli_test(experiment_unknown 2 "bogus" experiment bogus)
cli_test(experiment_bad_trials 2 "--trials" experiment monkey --trials 0 --out ${EXP}_bad)
cli_test(experiment_bad_operator 2 "--operator" experiment monkey --operator telepathy --out ${EXP}_bad)

# eigengrasp localize (images): the bundled tabletop render (two tag36h11 tags of 0.05 m)
set(TT ${PROJECT_SOURCE_DIR}/datasets/scenes/tabletop)
set(IMG ${TT}/image.png)
cli_test(localize_tags 0 "." localize --image ${IMG} --camera ${TT}/camera.yaml --tag-size 0.05
         --out ${CMAKE_CURRENT_BINARY_DIR}/tags.json --annotate ${CMAKE_CURRENT_BINARY_DIR}/tags.png)
cli_test(localize_registry 0 "." localize --image ${IMG} --camera ${TT}/camera.yaml --registry ${TT}/tags.yaml
         --out ${CMAKE_CURRENT_BINARY_DIR}/objects.json)
cli_test(localize_no_tag 1 "." localize --image ${PROJECT_SOURCE_DIR}/docs/img/plan_mug.png --camera ${D}/camera_nosize.yaml --tag-size 0.1)
cli_test(localize_camera_size_mismatch 2 "plan_mug.png.*calibrated for 640 × 480 px, the image is 1280 × 320" localize --image ${PROJECT_SOURCE_DIR}/docs/img/plan_mug.png --camera ${D}/camera_700.yaml --tag-size 0.1)
cli_test(localize_unreadable_image 2 "bad_mesh.obj.*unreadable image" localize --image ${D}/bad_mesh.obj --camera ${D}/camera_700.yaml --tag-size 0.1)
cli_test(localize_missing_image 2 "/no/image.png.*no such image" localize --image /no/image.png --camera ${D}/camera_700.yaml --tag-size 0.1)
cli_test(localize_no_intrinsics 2 "camera_matrix: missing" localize --image ${IMG} --camera ${D}/camera_no_matrix.yaml --tag-size 0.1)
cli_test(localize_no_camera 2 "--camera is required" localize --image ${IMG} --tag-size 0.1)
cli_test(localize_wrong_family 2 "unknown tag family 'tag99h9'" localize --image ${IMG} --camera ${TT}/camera.yaml --tag-size 0.1 --family tag99h9)
cli_test(localize_no_size 2 "--tag-size" localize --image ${IMG} --camera ${TT}/camera.yaml)
add_test(NAME cli.localize_world_frame COMMAND bash -c
  "${CLI} localize --image ${IMG} --camera ${TT}/camera.yaml --registry ${TT}/tags.yaml --camera-pose 0,0,1,1,0,0,0 \
     --out ${CMAKE_CURRENT_BINARY_DIR}/world.json > /dev/null && grep -q T_world_object ${CMAKE_CURRENT_BINARY_DIR}/world.json && echo ok")
set_tests_properties(cli.localize_world_frame PROPERTIES PASS_REGULAR_EXPRESSION "^ok")
cli_test(localize_bad_camera_pose 2 "--camera-pose: expected" localize --image ${IMG} --camera ${TT}/camera.yaml --tag-size 0.2 --camera-pose 1,2,3)
# ViSP's benchmark render (GPL, in ../shared/data only): skipped without it.
set(VISP ${EIGENGRASP_SHARED_DATA}/visp-images/AprilTag/benchmark/640x480/tag36_11_640x480.png)
cli_test_needs(localize_visp_registry ${VISP} 0 "." localize --image ${VISP} --camera ${D}/camera_700.yaml --registry ${D}/visp_registry.yaml
               --out ${CMAKE_CURRENT_BINARY_DIR}/visp_objects.json)

# eigengrasp localize (point clouds): PCL's Kinect frame and milk model, shipped in datasets/scenes/kinect_milk
set(KM ${PROJECT_SOURCE_DIR}/datasets/scenes/kinect_milk)
set(MILK ${KM}/scan.pcd)
add_test(NAME cli.localize_cloud_milk COMMAND bash -c
  "${CLI} localize --cloud ${MILK} --models ${KM}/models --out ${CMAKE_CURRENT_BINARY_DIR}/cloud.json \
     --annotate ${CMAKE_CURRENT_BINARY_DIR}/cloud.png > /dev/null && \
   grep -q '\"source\": \"registration\"' ${CMAKE_CURRENT_BINARY_DIR}/cloud.json && grep -A1 '\"symmetry\": {' ${CMAKE_CURRENT_BINARY_DIR}/cloud.json | grep -q '\"kind\"' && test -s ${CMAKE_CURRENT_BINARY_DIR}/cloud.png && echo ok")
set_tests_properties(cli.localize_cloud_milk PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "^ok")
# Standing as scanned only: the milk (standing) is still found.
add_test(NAME cli.localize_cloud_upright_only COMMAND bash -c
  "${CLI} localize --cloud ${MILK} --models ${KM}/models --upright-only --out ${CMAKE_CURRENT_BINARY_DIR}/upright.json > /dev/null && \
   grep -q '\"source\": \"registration\"' ${CMAKE_CURRENT_BINARY_DIR}/upright.json && echo ok")
set_tests_properties(cli.localize_cloud_upright_only PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "^ok")
cli_test(localize_cloud_hulls 0 "." localize --cloud ${MILK} --unknown-as-hull --out ${CMAKE_CURRENT_BINARY_DIR}/hulls.json)
cli_test(localize_cloud_no_objects 1 "." localize --cloud ${MILK})
set(MUG_STEREO ${EIGENGRASP_SHARED_DATA}/pcl/test/table_scene_mug_stereo_textured.pcd)
cli_test_needs(localize_cloud_stereo_hulls ${MUG_STEREO} 0 "." localize --cloud ${MUG_STEREO} --unknown-as-hull --out ${CMAKE_CURRENT_BINARY_DIR}/stereo_hulls.json)
cli_test(localize_cloud_missing 2 "/no/scene.pcd.*no such point cloud" localize --cloud /no/scene.pcd)
cli_test(localize_cloud_not_a_cloud 2 "bad_mesh.obj.*not a point cloud format" localize --cloud ${D}/bad_mesh.obj)
cli_test(localize_cloud_nan 2 "nan_cloud.pcd.*no finite point" localize --cloud ${D}/nan_cloud.pcd)
cli_test(localize_cloud_junk 2 "junk_cloud.pcd.*not a PCD file" localize --cloud ${D}/junk_cloud.pcd)
cli_test(localize_cloud_no_models 2 "/no/models.*no such models folder" localize --cloud ${MILK} --models /no/models)

cli_test(reach_missing_scene 2 "/no/scene.yaml.*no such scene" reach --scene /no/scene.yaml --grasps ${D}/reach_box_grasps.json --out none.json)
cli_test(reach_missing_grasps 2 "/no/grasps.json.*no such grasps file" reach --scene ${D}/reach_box.yaml --grasps /no/grasps.json)
cli_test(reach_bad_plan_time 2 "plan-time" reach --scene ${D}/reach_box.yaml --grasps ${D}/reach_box_grasps.json --plan-time -1)
cli_test(reach_box 0 "reached grasp 1" reach --scene ${D}/reach_box.yaml --grasps ${D}/reach_box_grasps.json --out ${CMAKE_CURRENT_BINARY_DIR}/reach.json)
cli_test(run_missing_scene 2 "/no/run.yaml.*no such scene file" run --scene /no/run.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/run_missing)
cli_test(run_tabletop 0 "run: mug, grasp" run --scene ${PROJECT_SOURCE_DIR}/datasets/scenes/tabletop/run.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/run_tabletop --no-render)

# The bad-input campaign (issue 13, docs/RELIABILITY.md): inputs that once crashed, hung or were accepted
# without a word. Each must exit 2 with one line naming the file and the problem, well within the test's
# timeout (expect_exit.sh kills at 60 s; each takes well under a second).
set(BAD ${D}/bad)
set(RB ${D}/reach_box.yaml)
cli_test(bad_ply_face_index_mesh 2 "face_index.ply.*names vertex 7" mesh ${BAD}/face_index.ply)
cli_test(bad_ply_face_index_plan 2 "face_index.ply.*names vertex 7" plan --object ${BAD}/face_index.ply --budget 100ms --out none.json)
cli_test(bad_ply_face_index_autograsp 2 "face_index.ply.*names vertex 7" autograsp --object ${BAD}/face_index.ply --out none)
cli_test(bad_ply_ten_million 2 "ten_million.ply.*cannot hold them" mesh ${BAD}/ten_million.ply)
cli_test(bad_pcd_wrapping 2 "wrapping.pcd.*not a whole number" localize --cloud ${BAD}/wrapping.pcd)
cli_test(bad_pcd_huge_points 2 "huge_points.pcd.*POINTS" localize --cloud ${BAD}/huge_points.pcd)
cli_test(bad_png_one_pixel 2 "one_pixel.png.*calibrated for 640 × 480 px, the image is 1 × 1" localize --image ${BAD}/one_pixel.png --camera ${D}/camera_700.yaml --tag-size 0.1)
cli_test(bad_png_one_pixel_no_size 1 "." localize --image ${BAD}/one_pixel.png --camera ${D}/camera_nosize.yaml --tag-size 0.1)
cli_test(bad_jpeg_huge 2 "huge.jpg.*65500 × 65500 px" localize --image ${BAD}/huge.jpg --camera ${D}/camera_700.yaml --tag-size 0.1)
cli_test(bad_obj_truncated 2 "truncated.obj.*line 9: a vertex needs three numbers" mesh ${BAD}/truncated.obj)
cli_test(bad_obj_inside_out 2 "inside out" plan --object ${BAD}/inside_out.obj --budget 100ms --out none.json)
cli_test(bad_run_negative_budget 2 "run_negative_budget.yaml: plan.budget: -1 is outside" run --scene ${BAD}/run_negative_budget.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_run)
cli_test(bad_run_nan_budget 2 "run_nan_budget.yaml: plan.budget: .nan is not finite" run --scene ${BAD}/run_nan_budget.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_run)
cli_test(bad_run_negative_plan_time 2 "reach.plan_time: -1 is outside" run --scene ${BAD}/run_negative_plan_time.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_run)
cli_test(bad_run_nan_plan_time 2 "reach.plan_time: .nan is not finite" run --scene ${BAD}/run_nan_plan_time.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_run)
cli_test(bad_run_negative_standoff 2 "reach.standoff: -0.1 is outside" run --scene ${BAD}/run_negative_standoff.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_run)
cli_test(bad_run_unknown_planner 2 "unknown planner 'Teleport'" run --scene ${BAD}/run_unknown_planner.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_run)
cli_test(bad_run_misspelled_key 2 "reach.plan_tme: unknown key \\(did you mean 'plan_time'" run --scene ${BAD}/run_misspelled_key.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_run)
cli_test(bad_run_bad_conversion 2 "run_bad_conversion.yaml: plan.budget: 'soon' is not a number" run --scene ${BAD}/run_bad_conversion.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_run)
cli_test(bad_run_huge_quaternion 2 "T_world_camera.quaternion_wxyz: a component is outside" run --scene ${BAD}/run_huge_quaternion.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_run)
cli_test(bad_reach_resolution 2 "resolution 0.000000 is outside" reach --scene ${RB} --grasps ${D}/reach_box_grasps.json --resolution 1e-9 --out none.json)
cli_test(bad_reach_resolution_small 2 "resolution 0.000010 is outside" reach --scene ${RB} --grasps ${D}/reach_box_grasps.json --resolution 1e-5 --out none.json)
cli_test(bad_reach_unknown_key 2 "reach_unknown_key.yaml: strat: unknown key \\(did you mean 'start'" reach --scene ${BAD}/reach_unknown_key.yaml --grasps ${D}/reach_box_grasps.json --out none.json)
cli_test(bad_reach_pose_unknown_key 2 "objects\\[0\\].pose.rotation: unknown key" reach --scene ${BAD}/reach_pose_unknown_key.yaml --grasps ${D}/reach_box_grasps.json --out none.json)
cli_test(bad_grasps_unknown_key 2 "grasps_unknown_key.json: grasps\\[0\\].epsilom: unknown key" reach --scene ${RB} --grasps ${BAD}/grasps_unknown_key.json --out none.json)
cli_test(bad_grasps_huge_quaternion 2 "grasps\\[0\\].T_object_palm.quaternion_wxyz: a component is outside" reach --scene ${RB} --grasps ${BAD}/grasps_huge_quaternion.json --out none.json)
cli_test(bad_trace_jump 2 "trace_jump.jsonl: line 2: t jumps" online --object mug --replay ${BAD}/trace_jump.jsonl)
cli_test(bad_hand_misspelled_key 2 "hand_misspelled.yaml: virtual_contact: unknown key \\(did you mean 'virtual_contacts'" hand info ${BAD}/hand_misspelled.yaml)
cli_test(bad_urdf_negative_box 2 "negative_box.urdf: box: a size of -0.1" hand info ${BAD}/hand_negative_box.yaml)
cli_test(bad_urdf_zero_cylinder 2 "zero_cylinder.urdf: cylinder: a size of 0" hand info ${BAD}/hand_zero_cylinder.yaml)
cli_test(bad_urdf_nan_sphere 2 "nan_sphere.urdf: link .palm.: a <collision> geometry could not be read" hand info ${BAD}/hand_nan_sphere.yaml)
cli_test(bad_camera_fx_zero 2 "camera_fx_zero.yaml: fx must be a positive number" localize --image ${IMG} --camera ${BAD}/camera_fx_zero.yaml --tag-size 0.05)
cli_test(bad_camera_skew 2 "camera_skew.yaml: camera_matrix: a skew" localize --image ${IMG} --camera ${BAD}/camera_skew.yaml --tag-size 0.05)
cli_test(bad_tag_size_huge 2 "--tag-size: must be in" localize --image ${IMG} --camera ${TT}/camera.yaml --tag-size 1e308)
cli_test(bad_registry_missing_mesh 2 "registry_missing_mesh.yaml: objects\\[0\\].mesh: no such file" localize --image ${IMG} --camera ${TT}/camera.yaml --registry ${BAD}/registry_missing_mesh.yaml)
cli_test(bad_registry_garbage_mesh 2 "garbage.obj" localize --image ${IMG} --camera ${TT}/camera.yaml --registry ${BAD}/registry_garbage_mesh.yaml)
cli_test(bad_eval_scalar_sigmas 2 "eval_scalar_sigmas.yaml: sigmas: expected a list" eval --dataset ${BAD}/eval_scalar_sigmas.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_eval)
cli_test(bad_eval_empty_hands 2 "eval_empty_hands.yaml: hands: an empty list" eval --dataset ${BAD}/eval_empty_hands.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_eval)
cli_test(bad_eval_report_budgets 2 "eval_bad_report_budgets.yaml: report_budgets\\[1\\]: 'banana' is not a number" eval --dataset ${BAD}/eval_bad_report_budgets.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_eval)
cli_test(bad_eval_misspelled_key 2 "eval_misspelled_key.yaml: seed: unknown key \\(did you mean 'seeds'" eval --dataset ${BAD}/eval_misspelled_key.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/bad_eval)
cli_test(bad_plan_threads 2 "--threads" plan --threads 65 --budget 100ms --out none.json)

# Scale-out: mpirun -n 2 over eval --shard, then eval merge, equals one whole run.
add_test(NAME scaleout.mpirun_eval_shards COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_eval_test.sh ${CLI})
set_tests_properties(scaleout.mpirun_eval_shards PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "merged trials equal the whole run|SKIP"
                     ENVIRONMENT "EIGENGRASP_DATASETS=${PROJECT_SOURCE_DIR}/datasets")
# The run's glTF through the Khronos validator (an npm test tool): 0 errors.
add_test(NAME gltf.khronos_validator COMMAND ${PROJECT_SOURCE_DIR}/tests/tools/gltf/gltf_validator_test.sh ${CLI}
         ${PROJECT_SOURCE_DIR}/datasets/scenes/tabletop/run.yaml)
set_tests_properties(gltf.khronos_validator PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 PASS_REGULAR_EXPRESSION ": 0 errors"
                     ENVIRONMENT "EIGENGRASP_DATASETS=${PROJECT_SOURCE_DIR}/datasets")

# eigengrasp simulate (docs/SIMULATION.md): a grasps file in MuJoCo; bad input exits 2 with the problem named.
cli_test(simulate 0 "of 4 held" simulate --grasps ${D}/barrett_can_grasps.json --out ${CMAKE_CURRENT_BINARY_DIR}/sim.json
         --render ${CMAKE_CURRENT_BINARY_DIR}/held.png --export-mjcf ${CMAKE_CURRENT_BINARY_DIR}/sim.xml)
cli_test(simulate_normals 0 "." simulate --grasps ${D}/barrett_can_grasps.json --squeeze-along normals --out ${CMAKE_CURRENT_BINARY_DIR}/sim_normals.json)
cli_test(simulate_unknown_squeeze 2 "--squeeze-recipe.*'sideways' is not forces, balanced, closing, normals, bodex or scaled" simulate --grasps ${D}/barrett_can_grasps.json --squeeze-recipe sideways)
cli_test(simulate_dexgraspbench_needs_hand_and_object 2 "give --hand and --object" simulate --dexgraspbench ${D}/barrett_can_grasps.json)
cli_test(simulate_dexgraspbench_bad_file 2 "barrett_can_grasps.json: .*unknown key" simulate --dexgraspbench ${D}/barrett_can_grasps.json --hand barrett --object soup_can)
cli_test(simulate_missing_grasps 2 "nosuch.json.*no such grasps file" simulate --grasps ${D}/nosuch.json)
cli_test(simulate_unknown_protocol 2 "--protocol.*'sideways' is not force or tabletop" simulate --grasps ${D}/barrett_can_grasps.json --protocol sideways)
cli_test(simulate_grasps_for_another_hand 2 "the grasps are for hand 'barrett', not 'human20'" simulate --grasps ${D}/barrett_can_grasps.json --hand human20)
cli_test(simulate_bad_object 2 "nosuchobject" simulate --grasps ${D}/barrett_can_grasps.json --object nosuchobject)
cli_test(eval_unknown_plan_for 2 "--plan-for.*'fun' is not physics or geometry" eval --dataset ${PROJECT_SOURCE_DIR}/datasets/eval/ycb.yaml --plan-for fun --out ${CMAKE_CURRENT_BINARY_DIR}/ev_bad)
cli_test(plan_for_physics_bad_plan_on 2 "--plan-on.*'voxels' is not mesh or hulls" plan --for-physics --plan-on voxels --budget 100ms --out none.json)
cli_test(plan_bad_min_margin 2 "--min-margin" plan --min-margin -1 --budget 100ms --out none.json)
cli_test(eval_unknown_plan_on 2 "--plan-on.*'voxels' is not mesh or hulls" eval --dataset ${PROJECT_SOURCE_DIR}/datasets/eval/ycb.yaml --plan-on voxels --out ${CMAKE_CURRENT_BINARY_DIR}/ev_bad)
cli_test(plan_unknown_plan_on 2 "--plan-on.*'voxels' is not mesh or hulls" plan --plan-on voxels --out ${CMAKE_CURRENT_BINARY_DIR}/bad_plan_on.json)
cli_test(plan_min_epsilon_out_of_range 2 "min-epsilon" plan --min-epsilon 1.5 --out ${CMAKE_CURRENT_BINARY_DIR}/bad_eps.json)
cli_test(eval_unknown_simulate 2 "--simulate.*'wobble' is not force or tabletop" eval --dataset ${PROJECT_SOURCE_DIR}/datasets/eval/ycb.yaml --simulate wobble --out ${CMAKE_CURRENT_BINARY_DIR}/ev_bad)
add_test(NAME cli.simulate_export_opens_in_mujocos_tools
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mujoco_tools_test.sh ${CLI} ${D}/barrett_can_grasps.json ${CMAKE_CURRENT_BINARY_DIR}/mujoco_tools)
set_tests_properties(cli.simulate_export_opens_in_mujocos_tools PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77
                     ENVIRONMENT "EIGENGRASP_DATASETS=${PROJECT_SOURCE_DIR}/datasets;EIGENGRASP_CACHE=${CMAKE_BINARY_DIR}/test_cache")

# hand new (issue 17): a hand drafted from a shipped URDF plans; bad input exits 2 naming the file.
cli_test(hand_new_human20 0 "check soup_can: form-closure grasp" hand new --from ${PROJECT_SOURCE_DIR}/datasets/hands/human20/human20.urdf
         --out ${CMAKE_CURRENT_BINARY_DIR}/hand_new_human20 --json ${CMAKE_CURRENT_BINARY_DIR}/hand_new_human20/report.json)
cli_test(hand_new_missing_file 2 "nosuch.urdf.*no such file" hand new --from ${CMAKE_CURRENT_BINARY_DIR}/nosuch.urdf --out ${CMAKE_CURRENT_BINARY_DIR}/hand_new_bad)
cli_test(hand_new_unknown_palm 2 "palm.*no link 'wrist'" hand new --from ${PROJECT_SOURCE_DIR}/datasets/hands/human20/human20.urdf --palm wrist
         --out ${CMAKE_CURRENT_BINARY_DIR}/hand_new_bad)
cli_test(hand_info_allegro 0 "allegro" hand info allegro)
cli_test(hand_info_robotiq 0 "parallel jaw" hand info robotiq_2f85)
