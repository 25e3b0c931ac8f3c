/* old_names.h - TRANSITIONAL: the names drivers/result had before its res_ / RES_ prefix,
   so callers build until they are renamed (the rename sed script). Removed once they are. */
#ifndef RES_OLD_NAMES_H
#define RES_OLD_NAMES_H
#define mdq_judge_status res_judge_status
#define MDQ_JUDGE_OK RES_JUDGE_OK
#define MDQ_JUDGE_WEAK RES_JUDGE_WEAK
#define MDQ_JUDGE_AMBIGUOUS RES_JUDGE_AMBIGUOUS
#define MDQ_JUDGE_INCONSISTENT RES_JUDGE_INCONSISTENT
#define MDQ_JUDGE_TOO_FEW RES_JUDGE_TOO_FEW
#define MDQ_JUDGE_DEGENERATE RES_JUDGE_DEGENERATE
#define MDQ_JUDGE_FAILED RES_JUDGE_FAILED
#define mdq_judge_status_name res_judge_status_name
#define mdq_judge_exit_code res_judge_exit_code
#define mdq_judge_usable res_judge_usable
#define mdq_judge_transform_name res_judge_transform_name
#define mdq_judge_y_name res_judge_y_name
#define mdq_judge_options res_judge_options
#define mdq_judge_options_default res_judge_options_default
#define mdq_judgement res_judgement
#define mdq_judge_run res_judge_run
#define mdq_judge_write_fields res_json_write_judgement
#define mdq_json_all_finite res_json_all_finite
#define mdq_json_number res_json_number
#define mdq_json_string res_json_string
#define mdq_json_array res_json_array
#define mdq_fmt res_fmt
#define MDQ_FMT_JSON RES_FMT_JSON
#define MDQ_FMT_YAML RES_FMT_YAML
#define MDQ_FMT_TEXT RES_FMT_TEXT
#define MDQ_FMT_ROS2 RES_FMT_ROS2
#define MDQ_FMT_EASY_HANDEYE RES_FMT_EASY_HANDEYE
#define MDQ_FMT_EASY_HANDEYE2 RES_FMT_EASY_HANDEYE2
#define MDQ_FMT_URDF RES_FMT_URDF
#define MDQ_FMT_FS100 RES_FMT_FS100
#define MDQ_FMT_MATRIX RES_FMT_MATRIX
#define MDQ_FMT_COUNT RES_FMT_COUNT
#define MDQ_FMT_NAMES RES_FMT_NAMES
#define MDQ_FMT_FRAME_MAX RES_FMT_FRAME_MAX
#define mdq_fmt_name res_fmt_name
#define mdq_fmt_parse res_fmt_parse
#define mdq_fmt_frame_valid res_fmt_frame_valid
#define mdq_fmt_default_parent res_fmt_default_parent
#define mdq_fmt_default_child res_fmt_default_child
#define mdq_fmt_result res_fmt_result
#define mdq_fmt_result_init res_fmt_result_init
#define mdq_fmt_status_usable res_fmt_status_usable
#define mdq_fmt_string res_fmt_string
#define mdq_fmt_save res_fmt_save
#define mdq_report_input res_report_input
#define mdq_report_html res_report_html
#define MDQ_REPORT_MAX_AXES RES_REPORT_MAX_AXES
#endif
