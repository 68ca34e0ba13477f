/* Table of every generated function, written by `python -m codegen`. Do not edit. */
#include "registry.h"
#include "zhang.h"
#include "ngamsom.h"
static const int zhang_mass_matrix_shape_in[] = {2, 1, 13, 1};
static const int zhang_mass_matrix_shape_out[] = {2, 2};
static const int zhang_coriolis_matrix_shape_in[] = {2, 1, 2, 1, 13, 1};
static const int zhang_coriolis_matrix_shape_out[] = {2, 2};
static const int zhang_gravity_shape_in[] = {2, 1, 13, 1};
static const int zhang_gravity_shape_out[] = {2, 1};
static const int zhang_bias_shape_in[] = {2, 1, 2, 1, 13, 1};
static const int zhang_bias_shape_out[] = {2, 1};
static const int zhang_forward_dynamics_shape_in[] = {2, 1, 2, 1, 2, 1, 13, 1};
static const int zhang_forward_dynamics_shape_out[] = {2, 1};
static const int zhang_inverse_dynamics_shape_in[] = {2, 1, 2, 1, 2, 1, 13, 1};
static const int zhang_inverse_dynamics_shape_out[] = {2, 1};
static const int zhang_forward_dynamics_jac_shape_in[] = {2, 1, 2, 1, 2, 1, 13, 1};
static const int zhang_forward_dynamics_jac_shape_out[] = {2, 2, 2, 2, 2, 2};
static const int zhang_energy_shape_in[] = {2, 1, 2, 1, 13, 1};
static const int zhang_energy_shape_out[] = {1, 1, 1, 1};
static const int zhang_rhs_shape_in[] = {1, 1, 4, 1, 2, 1, 13, 1};
static const int zhang_rhs_shape_out[] = {4, 1};
static const int zhang_rhs_jac_x_shape_in[] = {1, 1, 4, 1, 2, 1, 13, 1};
static const int zhang_rhs_jac_x_shape_out[] = {4, 4};
static const int zhang_fk_shape_in[] = {2, 1, 13, 1};
static const int zhang_fk_shape_out[] = {2, 1};
static const int zhang_jacobian_shape_in[] = {2, 1, 13, 1};
static const int zhang_jacobian_shape_out[] = {2, 2};
static const int zhang_fk_vel_shape_in[] = {2, 1, 2, 1, 13, 1};
static const int zhang_fk_vel_shape_out[] = {2, 1};
static const int zhang_fk_acc_shape_in[] = {2, 1, 2, 1, 2, 1, 13, 1};
static const int zhang_fk_acc_shape_out[] = {2, 1};
static const int zhang_ik_shape_in[] = {2, 1, 1, 1, 13, 1};
static const int zhang_ik_shape_out[] = {2, 1};
static const int zhang_ik_vel_shape_in[] = {2, 1, 2, 1, 13, 1};
static const int zhang_ik_vel_shape_out[] = {2, 1};
static const int zhang_ik_acc_shape_in[] = {2, 1, 2, 1, 2, 1, 13, 1};
static const int zhang_ik_acc_shape_out[] = {2, 1};
static const int zhang_jv_shape_in[] = {2, 1, 13, 1};
static const int zhang_jv_shape_out[] = {2, 2};
static const int zhang_lspb_reference_shape_in[] = {1, 1, 18, 1};
static const int zhang_lspb_reference_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_lspb_pid_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int zhang_lspb_pid_rhs_shape_out[] = {6, 1};
static const int zhang_lspb_pid_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int zhang_lspb_pid_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_lspb_pid_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int zhang_lspb_pid_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_lspb_pid_tracking_state_shape_in[] = {1, 1, 2, 1, 46, 1};
static const int zhang_lspb_pid_tracking_state_shape_out[] = {6, 1};
static const int zhang_lspb_pid_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 55, 1};
static const int zhang_lspb_pid_digital_step_shape_out[] = {2, 1, 12, 1};
static const int zhang_lspb_pid_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int zhang_lspb_pid_digital_rhs_shape_out[] = {16, 1};
static const int zhang_lspb_pid_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int zhang_lspb_pid_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int zhang_lspb_pid_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int zhang_lspb_pid_digital_jump_shape_out[] = {16, 1};
static const int zhang_lspb_pid_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int zhang_lspb_pid_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_lspb_smc_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 41, 1};
static const int zhang_lspb_smc_rhs_shape_out[] = {6, 1};
static const int zhang_lspb_smc_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 41, 1};
static const int zhang_lspb_smc_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_lspb_smc_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 41, 1};
static const int zhang_lspb_smc_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_lspb_smc_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 50, 1};
static const int zhang_lspb_smc_digital_step_shape_out[] = {2, 1, 12, 1};
static const int zhang_lspb_smc_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 50, 1};
static const int zhang_lspb_smc_digital_rhs_shape_out[] = {16, 1};
static const int zhang_lspb_smc_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 50, 1};
static const int zhang_lspb_smc_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int zhang_lspb_smc_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 50, 1};
static const int zhang_lspb_smc_digital_jump_shape_out[] = {16, 1};
static const int zhang_lspb_smc_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 50, 1};
static const int zhang_lspb_smc_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_lspb_ctc_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int zhang_lspb_ctc_rhs_shape_out[] = {6, 1};
static const int zhang_lspb_ctc_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int zhang_lspb_ctc_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_lspb_ctc_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int zhang_lspb_ctc_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_lspb_ctc_tracking_state_shape_in[] = {1, 1, 2, 1, 42, 1};
static const int zhang_lspb_ctc_tracking_state_shape_out[] = {6, 1};
static const int zhang_lspb_ctc_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 51, 1};
static const int zhang_lspb_ctc_digital_step_shape_out[] = {2, 1, 12, 1};
static const int zhang_lspb_ctc_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int zhang_lspb_ctc_digital_rhs_shape_out[] = {16, 1};
static const int zhang_lspb_ctc_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int zhang_lspb_ctc_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int zhang_lspb_ctc_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int zhang_lspb_ctc_digital_jump_shape_out[] = {16, 1};
static const int zhang_lspb_ctc_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int zhang_lspb_ctc_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_lspb_none_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 34, 1};
static const int zhang_lspb_none_rhs_shape_out[] = {6, 1};
static const int zhang_lspb_none_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 34, 1};
static const int zhang_lspb_none_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_lspb_none_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 34, 1};
static const int zhang_lspb_none_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_lspb_none_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 43, 1};
static const int zhang_lspb_none_digital_step_shape_out[] = {2, 1, 12, 1};
static const int zhang_lspb_none_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 43, 1};
static const int zhang_lspb_none_digital_rhs_shape_out[] = {16, 1};
static const int zhang_lspb_none_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 43, 1};
static const int zhang_lspb_none_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int zhang_lspb_none_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 43, 1};
static const int zhang_lspb_none_digital_jump_shape_out[] = {16, 1};
static const int zhang_lspb_none_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 43, 1};
static const int zhang_lspb_none_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_lspb_drive_pid_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int zhang_lspb_drive_pid_rhs_shape_out[] = {6, 1};
static const int zhang_lspb_drive_pid_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int zhang_lspb_drive_pid_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_lspb_drive_pid_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int zhang_lspb_drive_pid_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_lspb_drive_pid_tracking_state_shape_in[] = {1, 1, 2, 1, 45, 1};
static const int zhang_lspb_drive_pid_tracking_state_shape_out[] = {6, 1};
static const int zhang_lspb_drive_pid_x3_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int zhang_lspb_drive_pid_x3_rhs_shape_out[] = {6, 1};
static const int zhang_lspb_drive_pid_x3_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int zhang_lspb_drive_pid_x3_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_lspb_drive_pid_x3_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int zhang_lspb_drive_pid_x3_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_lspb_drive_pid_x3_tracking_state_shape_in[] = {1, 1, 2, 1, 45, 1};
static const int zhang_lspb_drive_pid_x3_tracking_state_shape_out[] = {6, 1};
static const int zhang_lspb_drive_pid_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 54, 1};
static const int zhang_lspb_drive_pid_digital_step_shape_out[] = {2, 1, 12, 1};
static const int zhang_lspb_drive_pid_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 54, 1};
static const int zhang_lspb_drive_pid_digital_rhs_shape_out[] = {16, 1};
static const int zhang_lspb_drive_pid_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 54, 1};
static const int zhang_lspb_drive_pid_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int zhang_lspb_drive_pid_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 54, 1};
static const int zhang_lspb_drive_pid_digital_jump_shape_out[] = {16, 1};
static const int zhang_lspb_drive_pid_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 54, 1};
static const int zhang_lspb_drive_pid_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_reference_shape_in[] = {1, 1, 19, 1};
static const int zhang_sinusoid_reference_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_pid_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 47, 1};
static const int zhang_sinusoid_pid_rhs_shape_out[] = {6, 1};
static const int zhang_sinusoid_pid_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 47, 1};
static const int zhang_sinusoid_pid_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_sinusoid_pid_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 47, 1};
static const int zhang_sinusoid_pid_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_pid_tracking_state_shape_in[] = {1, 1, 2, 1, 47, 1};
static const int zhang_sinusoid_pid_tracking_state_shape_out[] = {6, 1};
static const int zhang_sinusoid_pid_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 56, 1};
static const int zhang_sinusoid_pid_digital_step_shape_out[] = {2, 1, 12, 1};
static const int zhang_sinusoid_pid_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 56, 1};
static const int zhang_sinusoid_pid_digital_rhs_shape_out[] = {16, 1};
static const int zhang_sinusoid_pid_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 56, 1};
static const int zhang_sinusoid_pid_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int zhang_sinusoid_pid_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 56, 1};
static const int zhang_sinusoid_pid_digital_jump_shape_out[] = {16, 1};
static const int zhang_sinusoid_pid_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 56, 1};
static const int zhang_sinusoid_pid_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_smc_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int zhang_sinusoid_smc_rhs_shape_out[] = {6, 1};
static const int zhang_sinusoid_smc_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int zhang_sinusoid_smc_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_sinusoid_smc_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int zhang_sinusoid_smc_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_smc_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 51, 1};
static const int zhang_sinusoid_smc_digital_step_shape_out[] = {2, 1, 12, 1};
static const int zhang_sinusoid_smc_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int zhang_sinusoid_smc_digital_rhs_shape_out[] = {16, 1};
static const int zhang_sinusoid_smc_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int zhang_sinusoid_smc_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int zhang_sinusoid_smc_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int zhang_sinusoid_smc_digital_jump_shape_out[] = {16, 1};
static const int zhang_sinusoid_smc_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int zhang_sinusoid_smc_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_ctc_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 43, 1};
static const int zhang_sinusoid_ctc_rhs_shape_out[] = {6, 1};
static const int zhang_sinusoid_ctc_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 43, 1};
static const int zhang_sinusoid_ctc_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_sinusoid_ctc_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 43, 1};
static const int zhang_sinusoid_ctc_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_ctc_tracking_state_shape_in[] = {1, 1, 2, 1, 43, 1};
static const int zhang_sinusoid_ctc_tracking_state_shape_out[] = {6, 1};
static const int zhang_sinusoid_ctc_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 52, 1};
static const int zhang_sinusoid_ctc_digital_step_shape_out[] = {2, 1, 12, 1};
static const int zhang_sinusoid_ctc_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 52, 1};
static const int zhang_sinusoid_ctc_digital_rhs_shape_out[] = {16, 1};
static const int zhang_sinusoid_ctc_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 52, 1};
static const int zhang_sinusoid_ctc_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int zhang_sinusoid_ctc_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 52, 1};
static const int zhang_sinusoid_ctc_digital_jump_shape_out[] = {16, 1};
static const int zhang_sinusoid_ctc_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 52, 1};
static const int zhang_sinusoid_ctc_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_none_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 35, 1};
static const int zhang_sinusoid_none_rhs_shape_out[] = {6, 1};
static const int zhang_sinusoid_none_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 35, 1};
static const int zhang_sinusoid_none_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_sinusoid_none_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 35, 1};
static const int zhang_sinusoid_none_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_none_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 44, 1};
static const int zhang_sinusoid_none_digital_step_shape_out[] = {2, 1, 12, 1};
static const int zhang_sinusoid_none_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 44, 1};
static const int zhang_sinusoid_none_digital_rhs_shape_out[] = {16, 1};
static const int zhang_sinusoid_none_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 44, 1};
static const int zhang_sinusoid_none_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int zhang_sinusoid_none_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 44, 1};
static const int zhang_sinusoid_none_digital_jump_shape_out[] = {16, 1};
static const int zhang_sinusoid_none_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 44, 1};
static const int zhang_sinusoid_none_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_drive_pid_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int zhang_sinusoid_drive_pid_rhs_shape_out[] = {6, 1};
static const int zhang_sinusoid_drive_pid_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int zhang_sinusoid_drive_pid_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_sinusoid_drive_pid_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int zhang_sinusoid_drive_pid_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_drive_pid_tracking_state_shape_in[] = {1, 1, 2, 1, 46, 1};
static const int zhang_sinusoid_drive_pid_tracking_state_shape_out[] = {6, 1};
static const int zhang_sinusoid_drive_pid_x3_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int zhang_sinusoid_drive_pid_x3_rhs_shape_out[] = {6, 1};
static const int zhang_sinusoid_drive_pid_x3_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int zhang_sinusoid_drive_pid_x3_rhs_jac_x_shape_out[] = {6, 6};
static const int zhang_sinusoid_drive_pid_x3_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int zhang_sinusoid_drive_pid_x3_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int zhang_sinusoid_drive_pid_x3_tracking_state_shape_in[] = {1, 1, 2, 1, 46, 1};
static const int zhang_sinusoid_drive_pid_x3_tracking_state_shape_out[] = {6, 1};
static const int zhang_sinusoid_drive_pid_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 55, 1};
static const int zhang_sinusoid_drive_pid_digital_step_shape_out[] = {2, 1, 12, 1};
static const int zhang_sinusoid_drive_pid_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int zhang_sinusoid_drive_pid_digital_rhs_shape_out[] = {16, 1};
static const int zhang_sinusoid_drive_pid_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int zhang_sinusoid_drive_pid_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int zhang_sinusoid_drive_pid_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int zhang_sinusoid_drive_pid_digital_jump_shape_out[] = {16, 1};
static const int zhang_sinusoid_drive_pid_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int zhang_sinusoid_drive_pid_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_mass_matrix_shape_in[] = {2, 1, 13, 1};
static const int ngamsom_mass_matrix_shape_out[] = {2, 2};
static const int ngamsom_coriolis_matrix_shape_in[] = {2, 1, 2, 1, 13, 1};
static const int ngamsom_coriolis_matrix_shape_out[] = {2, 2};
static const int ngamsom_gravity_shape_in[] = {2, 1, 13, 1};
static const int ngamsom_gravity_shape_out[] = {2, 1};
static const int ngamsom_bias_shape_in[] = {2, 1, 2, 1, 13, 1};
static const int ngamsom_bias_shape_out[] = {2, 1};
static const int ngamsom_forward_dynamics_shape_in[] = {2, 1, 2, 1, 2, 1, 13, 1};
static const int ngamsom_forward_dynamics_shape_out[] = {2, 1};
static const int ngamsom_inverse_dynamics_shape_in[] = {2, 1, 2, 1, 2, 1, 13, 1};
static const int ngamsom_inverse_dynamics_shape_out[] = {2, 1};
static const int ngamsom_forward_dynamics_jac_shape_in[] = {2, 1, 2, 1, 2, 1, 13, 1};
static const int ngamsom_forward_dynamics_jac_shape_out[] = {2, 2, 2, 2, 2, 2};
static const int ngamsom_energy_shape_in[] = {2, 1, 2, 1, 13, 1};
static const int ngamsom_energy_shape_out[] = {1, 1, 1, 1};
static const int ngamsom_rhs_shape_in[] = {1, 1, 4, 1, 2, 1, 13, 1};
static const int ngamsom_rhs_shape_out[] = {4, 1};
static const int ngamsom_rhs_jac_x_shape_in[] = {1, 1, 4, 1, 2, 1, 13, 1};
static const int ngamsom_rhs_jac_x_shape_out[] = {4, 4};
static const int ngamsom_fk_shape_in[] = {2, 1, 13, 1};
static const int ngamsom_fk_shape_out[] = {2, 1};
static const int ngamsom_jacobian_shape_in[] = {2, 1, 13, 1};
static const int ngamsom_jacobian_shape_out[] = {2, 2};
static const int ngamsom_fk_vel_shape_in[] = {2, 1, 2, 1, 13, 1};
static const int ngamsom_fk_vel_shape_out[] = {2, 1};
static const int ngamsom_fk_acc_shape_in[] = {2, 1, 2, 1, 2, 1, 13, 1};
static const int ngamsom_fk_acc_shape_out[] = {2, 1};
static const int ngamsom_ik_shape_in[] = {2, 1, 1, 1, 13, 1};
static const int ngamsom_ik_shape_out[] = {2, 1};
static const int ngamsom_ik_vel_shape_in[] = {2, 1, 2, 1, 13, 1};
static const int ngamsom_ik_vel_shape_out[] = {2, 1};
static const int ngamsom_ik_acc_shape_in[] = {2, 1, 2, 1, 2, 1, 13, 1};
static const int ngamsom_ik_acc_shape_out[] = {2, 1};
static const int ngamsom_error_lin_shape_in[] = {1, 1, 1, 1, 14, 1};
static const int ngamsom_error_lin_shape_out[] = {6, 6, 6, 2};
static const int ngamsom_perturbation_shape_in[] = {1, 1, 2, 1, 15, 1};
static const int ngamsom_perturbation_shape_out[] = {6, 1};
static const int ngamsom_floquet_rhs_shape_in[] = {1, 1, 36, 1, 27, 1};
static const int ngamsom_floquet_rhs_shape_out[] = {36, 1};
static const int ngamsom_lspb_reference_shape_in[] = {1, 1, 18, 1};
static const int ngamsom_lspb_reference_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_lspb_pid_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int ngamsom_lspb_pid_rhs_shape_out[] = {6, 1};
static const int ngamsom_lspb_pid_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int ngamsom_lspb_pid_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_lspb_pid_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int ngamsom_lspb_pid_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_lspb_pid_tracking_state_shape_in[] = {1, 1, 2, 1, 46, 1};
static const int ngamsom_lspb_pid_tracking_state_shape_out[] = {6, 1};
static const int ngamsom_lspb_pid_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 55, 1};
static const int ngamsom_lspb_pid_digital_step_shape_out[] = {2, 1, 12, 1};
static const int ngamsom_lspb_pid_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int ngamsom_lspb_pid_digital_rhs_shape_out[] = {16, 1};
static const int ngamsom_lspb_pid_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int ngamsom_lspb_pid_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int ngamsom_lspb_pid_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int ngamsom_lspb_pid_digital_jump_shape_out[] = {16, 1};
static const int ngamsom_lspb_pid_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int ngamsom_lspb_pid_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_lspb_smc_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 41, 1};
static const int ngamsom_lspb_smc_rhs_shape_out[] = {6, 1};
static const int ngamsom_lspb_smc_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 41, 1};
static const int ngamsom_lspb_smc_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_lspb_smc_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 41, 1};
static const int ngamsom_lspb_smc_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_lspb_smc_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 50, 1};
static const int ngamsom_lspb_smc_digital_step_shape_out[] = {2, 1, 12, 1};
static const int ngamsom_lspb_smc_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 50, 1};
static const int ngamsom_lspb_smc_digital_rhs_shape_out[] = {16, 1};
static const int ngamsom_lspb_smc_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 50, 1};
static const int ngamsom_lspb_smc_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int ngamsom_lspb_smc_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 50, 1};
static const int ngamsom_lspb_smc_digital_jump_shape_out[] = {16, 1};
static const int ngamsom_lspb_smc_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 50, 1};
static const int ngamsom_lspb_smc_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_lspb_ctc_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int ngamsom_lspb_ctc_rhs_shape_out[] = {6, 1};
static const int ngamsom_lspb_ctc_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int ngamsom_lspb_ctc_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_lspb_ctc_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int ngamsom_lspb_ctc_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_lspb_ctc_tracking_state_shape_in[] = {1, 1, 2, 1, 42, 1};
static const int ngamsom_lspb_ctc_tracking_state_shape_out[] = {6, 1};
static const int ngamsom_lspb_ctc_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 51, 1};
static const int ngamsom_lspb_ctc_digital_step_shape_out[] = {2, 1, 12, 1};
static const int ngamsom_lspb_ctc_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int ngamsom_lspb_ctc_digital_rhs_shape_out[] = {16, 1};
static const int ngamsom_lspb_ctc_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int ngamsom_lspb_ctc_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int ngamsom_lspb_ctc_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int ngamsom_lspb_ctc_digital_jump_shape_out[] = {16, 1};
static const int ngamsom_lspb_ctc_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int ngamsom_lspb_ctc_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_lspb_none_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 34, 1};
static const int ngamsom_lspb_none_rhs_shape_out[] = {6, 1};
static const int ngamsom_lspb_none_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 34, 1};
static const int ngamsom_lspb_none_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_lspb_none_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 34, 1};
static const int ngamsom_lspb_none_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_lspb_none_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 43, 1};
static const int ngamsom_lspb_none_digital_step_shape_out[] = {2, 1, 12, 1};
static const int ngamsom_lspb_none_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 43, 1};
static const int ngamsom_lspb_none_digital_rhs_shape_out[] = {16, 1};
static const int ngamsom_lspb_none_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 43, 1};
static const int ngamsom_lspb_none_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int ngamsom_lspb_none_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 43, 1};
static const int ngamsom_lspb_none_digital_jump_shape_out[] = {16, 1};
static const int ngamsom_lspb_none_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 43, 1};
static const int ngamsom_lspb_none_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_lspb_drive_pid_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int ngamsom_lspb_drive_pid_rhs_shape_out[] = {6, 1};
static const int ngamsom_lspb_drive_pid_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int ngamsom_lspb_drive_pid_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_lspb_drive_pid_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int ngamsom_lspb_drive_pid_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_lspb_drive_pid_tracking_state_shape_in[] = {1, 1, 2, 1, 45, 1};
static const int ngamsom_lspb_drive_pid_tracking_state_shape_out[] = {6, 1};
static const int ngamsom_lspb_drive_pid_x3_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int ngamsom_lspb_drive_pid_x3_rhs_shape_out[] = {6, 1};
static const int ngamsom_lspb_drive_pid_x3_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int ngamsom_lspb_drive_pid_x3_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_lspb_drive_pid_x3_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 45, 1};
static const int ngamsom_lspb_drive_pid_x3_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_lspb_drive_pid_x3_tracking_state_shape_in[] = {1, 1, 2, 1, 45, 1};
static const int ngamsom_lspb_drive_pid_x3_tracking_state_shape_out[] = {6, 1};
static const int ngamsom_lspb_drive_pid_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 54, 1};
static const int ngamsom_lspb_drive_pid_digital_step_shape_out[] = {2, 1, 12, 1};
static const int ngamsom_lspb_drive_pid_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 54, 1};
static const int ngamsom_lspb_drive_pid_digital_rhs_shape_out[] = {16, 1};
static const int ngamsom_lspb_drive_pid_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 54, 1};
static const int ngamsom_lspb_drive_pid_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int ngamsom_lspb_drive_pid_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 54, 1};
static const int ngamsom_lspb_drive_pid_digital_jump_shape_out[] = {16, 1};
static const int ngamsom_lspb_drive_pid_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 54, 1};
static const int ngamsom_lspb_drive_pid_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_reference_shape_in[] = {1, 1, 19, 1};
static const int ngamsom_sinusoid_reference_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_pid_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 47, 1};
static const int ngamsom_sinusoid_pid_rhs_shape_out[] = {6, 1};
static const int ngamsom_sinusoid_pid_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 47, 1};
static const int ngamsom_sinusoid_pid_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_sinusoid_pid_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 47, 1};
static const int ngamsom_sinusoid_pid_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_pid_tracking_state_shape_in[] = {1, 1, 2, 1, 47, 1};
static const int ngamsom_sinusoid_pid_tracking_state_shape_out[] = {6, 1};
static const int ngamsom_sinusoid_pid_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 56, 1};
static const int ngamsom_sinusoid_pid_digital_step_shape_out[] = {2, 1, 12, 1};
static const int ngamsom_sinusoid_pid_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 56, 1};
static const int ngamsom_sinusoid_pid_digital_rhs_shape_out[] = {16, 1};
static const int ngamsom_sinusoid_pid_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 56, 1};
static const int ngamsom_sinusoid_pid_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int ngamsom_sinusoid_pid_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 56, 1};
static const int ngamsom_sinusoid_pid_digital_jump_shape_out[] = {16, 1};
static const int ngamsom_sinusoid_pid_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 56, 1};
static const int ngamsom_sinusoid_pid_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_smc_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int ngamsom_sinusoid_smc_rhs_shape_out[] = {6, 1};
static const int ngamsom_sinusoid_smc_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int ngamsom_sinusoid_smc_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_sinusoid_smc_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 42, 1};
static const int ngamsom_sinusoid_smc_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_smc_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 51, 1};
static const int ngamsom_sinusoid_smc_digital_step_shape_out[] = {2, 1, 12, 1};
static const int ngamsom_sinusoid_smc_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int ngamsom_sinusoid_smc_digital_rhs_shape_out[] = {16, 1};
static const int ngamsom_sinusoid_smc_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int ngamsom_sinusoid_smc_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int ngamsom_sinusoid_smc_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int ngamsom_sinusoid_smc_digital_jump_shape_out[] = {16, 1};
static const int ngamsom_sinusoid_smc_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 51, 1};
static const int ngamsom_sinusoid_smc_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_ctc_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 43, 1};
static const int ngamsom_sinusoid_ctc_rhs_shape_out[] = {6, 1};
static const int ngamsom_sinusoid_ctc_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 43, 1};
static const int ngamsom_sinusoid_ctc_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_sinusoid_ctc_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 43, 1};
static const int ngamsom_sinusoid_ctc_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_ctc_tracking_state_shape_in[] = {1, 1, 2, 1, 43, 1};
static const int ngamsom_sinusoid_ctc_tracking_state_shape_out[] = {6, 1};
static const int ngamsom_sinusoid_ctc_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 52, 1};
static const int ngamsom_sinusoid_ctc_digital_step_shape_out[] = {2, 1, 12, 1};
static const int ngamsom_sinusoid_ctc_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 52, 1};
static const int ngamsom_sinusoid_ctc_digital_rhs_shape_out[] = {16, 1};
static const int ngamsom_sinusoid_ctc_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 52, 1};
static const int ngamsom_sinusoid_ctc_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int ngamsom_sinusoid_ctc_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 52, 1};
static const int ngamsom_sinusoid_ctc_digital_jump_shape_out[] = {16, 1};
static const int ngamsom_sinusoid_ctc_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 52, 1};
static const int ngamsom_sinusoid_ctc_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_none_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 35, 1};
static const int ngamsom_sinusoid_none_rhs_shape_out[] = {6, 1};
static const int ngamsom_sinusoid_none_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 35, 1};
static const int ngamsom_sinusoid_none_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_sinusoid_none_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 35, 1};
static const int ngamsom_sinusoid_none_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_none_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 44, 1};
static const int ngamsom_sinusoid_none_digital_step_shape_out[] = {2, 1, 12, 1};
static const int ngamsom_sinusoid_none_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 44, 1};
static const int ngamsom_sinusoid_none_digital_rhs_shape_out[] = {16, 1};
static const int ngamsom_sinusoid_none_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 44, 1};
static const int ngamsom_sinusoid_none_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int ngamsom_sinusoid_none_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 44, 1};
static const int ngamsom_sinusoid_none_digital_jump_shape_out[] = {16, 1};
static const int ngamsom_sinusoid_none_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 44, 1};
static const int ngamsom_sinusoid_none_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_drive_pid_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int ngamsom_sinusoid_drive_pid_rhs_shape_out[] = {6, 1};
static const int ngamsom_sinusoid_drive_pid_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int ngamsom_sinusoid_drive_pid_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_sinusoid_drive_pid_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int ngamsom_sinusoid_drive_pid_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_drive_pid_tracking_state_shape_in[] = {1, 1, 2, 1, 46, 1};
static const int ngamsom_sinusoid_drive_pid_tracking_state_shape_out[] = {6, 1};
static const int ngamsom_sinusoid_drive_pid_x3_rhs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int ngamsom_sinusoid_drive_pid_x3_rhs_shape_out[] = {6, 1};
static const int ngamsom_sinusoid_drive_pid_x3_rhs_jac_x_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int ngamsom_sinusoid_drive_pid_x3_rhs_jac_x_shape_out[] = {6, 6};
static const int ngamsom_sinusoid_drive_pid_x3_outputs_shape_in[] = {1, 1, 6, 1, 2, 1, 46, 1};
static const int ngamsom_sinusoid_drive_pid_x3_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
static const int ngamsom_sinusoid_drive_pid_x3_tracking_state_shape_in[] = {1, 1, 2, 1, 46, 1};
static const int ngamsom_sinusoid_drive_pid_x3_tracking_state_shape_out[] = {6, 1};
static const int ngamsom_sinusoid_drive_pid_digital_step_shape_in[] = {1, 1, 2, 1, 12, 1, 55, 1};
static const int ngamsom_sinusoid_drive_pid_digital_step_shape_out[] = {2, 1, 12, 1};
static const int ngamsom_sinusoid_drive_pid_digital_rhs_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int ngamsom_sinusoid_drive_pid_digital_rhs_shape_out[] = {16, 1};
static const int ngamsom_sinusoid_drive_pid_digital_rhs_jac_x_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int ngamsom_sinusoid_drive_pid_digital_rhs_jac_x_shape_out[] = {16, 16};
static const int ngamsom_sinusoid_drive_pid_digital_jump_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int ngamsom_sinusoid_drive_pid_digital_jump_shape_out[] = {16, 1};
static const int ngamsom_sinusoid_drive_pid_digital_outputs_shape_in[] = {1, 1, 16, 1, 5, 1, 55, 1};
static const int ngamsom_sinusoid_drive_pid_digital_outputs_shape_out[] = {2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1};
const scarapid_fn scarapid_functions[] = {
  {"zhang_mass_matrix", zhang_mass_matrix, zhang_mass_matrix_work, 2, 1, zhang_mass_matrix_shape_in, zhang_mass_matrix_shape_out},
  {"zhang_coriolis_matrix", zhang_coriolis_matrix, zhang_coriolis_matrix_work, 3, 1, zhang_coriolis_matrix_shape_in, zhang_coriolis_matrix_shape_out},
  {"zhang_gravity", zhang_gravity, zhang_gravity_work, 2, 1, zhang_gravity_shape_in, zhang_gravity_shape_out},
  {"zhang_bias", zhang_bias, zhang_bias_work, 3, 1, zhang_bias_shape_in, zhang_bias_shape_out},
  {"zhang_forward_dynamics", zhang_forward_dynamics, zhang_forward_dynamics_work, 4, 1, zhang_forward_dynamics_shape_in, zhang_forward_dynamics_shape_out},
  {"zhang_inverse_dynamics", zhang_inverse_dynamics, zhang_inverse_dynamics_work, 4, 1, zhang_inverse_dynamics_shape_in, zhang_inverse_dynamics_shape_out},
  {"zhang_forward_dynamics_jac", zhang_forward_dynamics_jac, zhang_forward_dynamics_jac_work, 4, 3, zhang_forward_dynamics_jac_shape_in, zhang_forward_dynamics_jac_shape_out},
  {"zhang_energy", zhang_energy, zhang_energy_work, 3, 2, zhang_energy_shape_in, zhang_energy_shape_out},
  {"zhang_rhs", zhang_rhs, zhang_rhs_work, 4, 1, zhang_rhs_shape_in, zhang_rhs_shape_out},
  {"zhang_rhs_jac_x", zhang_rhs_jac_x, zhang_rhs_jac_x_work, 4, 1, zhang_rhs_jac_x_shape_in, zhang_rhs_jac_x_shape_out},
  {"zhang_fk", zhang_fk, zhang_fk_work, 2, 1, zhang_fk_shape_in, zhang_fk_shape_out},
  {"zhang_jacobian", zhang_jacobian, zhang_jacobian_work, 2, 1, zhang_jacobian_shape_in, zhang_jacobian_shape_out},
  {"zhang_fk_vel", zhang_fk_vel, zhang_fk_vel_work, 3, 1, zhang_fk_vel_shape_in, zhang_fk_vel_shape_out},
  {"zhang_fk_acc", zhang_fk_acc, zhang_fk_acc_work, 4, 1, zhang_fk_acc_shape_in, zhang_fk_acc_shape_out},
  {"zhang_ik", zhang_ik, zhang_ik_work, 3, 1, zhang_ik_shape_in, zhang_ik_shape_out},
  {"zhang_ik_vel", zhang_ik_vel, zhang_ik_vel_work, 3, 1, zhang_ik_vel_shape_in, zhang_ik_vel_shape_out},
  {"zhang_ik_acc", zhang_ik_acc, zhang_ik_acc_work, 4, 1, zhang_ik_acc_shape_in, zhang_ik_acc_shape_out},
  {"zhang_jv", zhang_jv, zhang_jv_work, 2, 1, zhang_jv_shape_in, zhang_jv_shape_out},
  {"zhang_lspb_reference", zhang_lspb_reference, zhang_lspb_reference_work, 2, 6, zhang_lspb_reference_shape_in, zhang_lspb_reference_shape_out},
  {"zhang_lspb_pid_rhs", zhang_lspb_pid_rhs, zhang_lspb_pid_rhs_work, 4, 1, zhang_lspb_pid_rhs_shape_in, zhang_lspb_pid_rhs_shape_out},
  {"zhang_lspb_pid_rhs_jac_x", zhang_lspb_pid_rhs_jac_x, zhang_lspb_pid_rhs_jac_x_work, 4, 1, zhang_lspb_pid_rhs_jac_x_shape_in, zhang_lspb_pid_rhs_jac_x_shape_out},
  {"zhang_lspb_pid_outputs", zhang_lspb_pid_outputs, zhang_lspb_pid_outputs_work, 4, 8, zhang_lspb_pid_outputs_shape_in, zhang_lspb_pid_outputs_shape_out},
  {"zhang_lspb_pid_tracking_state", zhang_lspb_pid_tracking_state, zhang_lspb_pid_tracking_state_work, 3, 1, zhang_lspb_pid_tracking_state_shape_in, zhang_lspb_pid_tracking_state_shape_out},
  {"zhang_lspb_pid_digital_step", zhang_lspb_pid_digital_step, zhang_lspb_pid_digital_step_work, 4, 2, zhang_lspb_pid_digital_step_shape_in, zhang_lspb_pid_digital_step_shape_out},
  {"zhang_lspb_pid_digital_rhs", zhang_lspb_pid_digital_rhs, zhang_lspb_pid_digital_rhs_work, 4, 1, zhang_lspb_pid_digital_rhs_shape_in, zhang_lspb_pid_digital_rhs_shape_out},
  {"zhang_lspb_pid_digital_rhs_jac_x", zhang_lspb_pid_digital_rhs_jac_x, zhang_lspb_pid_digital_rhs_jac_x_work, 4, 1, zhang_lspb_pid_digital_rhs_jac_x_shape_in, zhang_lspb_pid_digital_rhs_jac_x_shape_out},
  {"zhang_lspb_pid_digital_jump", zhang_lspb_pid_digital_jump, zhang_lspb_pid_digital_jump_work, 4, 1, zhang_lspb_pid_digital_jump_shape_in, zhang_lspb_pid_digital_jump_shape_out},
  {"zhang_lspb_pid_digital_outputs", zhang_lspb_pid_digital_outputs, zhang_lspb_pid_digital_outputs_work, 4, 9, zhang_lspb_pid_digital_outputs_shape_in, zhang_lspb_pid_digital_outputs_shape_out},
  {"zhang_lspb_smc_rhs", zhang_lspb_smc_rhs, zhang_lspb_smc_rhs_work, 4, 1, zhang_lspb_smc_rhs_shape_in, zhang_lspb_smc_rhs_shape_out},
  {"zhang_lspb_smc_rhs_jac_x", zhang_lspb_smc_rhs_jac_x, zhang_lspb_smc_rhs_jac_x_work, 4, 1, zhang_lspb_smc_rhs_jac_x_shape_in, zhang_lspb_smc_rhs_jac_x_shape_out},
  {"zhang_lspb_smc_outputs", zhang_lspb_smc_outputs, zhang_lspb_smc_outputs_work, 4, 8, zhang_lspb_smc_outputs_shape_in, zhang_lspb_smc_outputs_shape_out},
  {"zhang_lspb_smc_digital_step", zhang_lspb_smc_digital_step, zhang_lspb_smc_digital_step_work, 4, 2, zhang_lspb_smc_digital_step_shape_in, zhang_lspb_smc_digital_step_shape_out},
  {"zhang_lspb_smc_digital_rhs", zhang_lspb_smc_digital_rhs, zhang_lspb_smc_digital_rhs_work, 4, 1, zhang_lspb_smc_digital_rhs_shape_in, zhang_lspb_smc_digital_rhs_shape_out},
  {"zhang_lspb_smc_digital_rhs_jac_x", zhang_lspb_smc_digital_rhs_jac_x, zhang_lspb_smc_digital_rhs_jac_x_work, 4, 1, zhang_lspb_smc_digital_rhs_jac_x_shape_in, zhang_lspb_smc_digital_rhs_jac_x_shape_out},
  {"zhang_lspb_smc_digital_jump", zhang_lspb_smc_digital_jump, zhang_lspb_smc_digital_jump_work, 4, 1, zhang_lspb_smc_digital_jump_shape_in, zhang_lspb_smc_digital_jump_shape_out},
  {"zhang_lspb_smc_digital_outputs", zhang_lspb_smc_digital_outputs, zhang_lspb_smc_digital_outputs_work, 4, 9, zhang_lspb_smc_digital_outputs_shape_in, zhang_lspb_smc_digital_outputs_shape_out},
  {"zhang_lspb_ctc_rhs", zhang_lspb_ctc_rhs, zhang_lspb_ctc_rhs_work, 4, 1, zhang_lspb_ctc_rhs_shape_in, zhang_lspb_ctc_rhs_shape_out},
  {"zhang_lspb_ctc_rhs_jac_x", zhang_lspb_ctc_rhs_jac_x, zhang_lspb_ctc_rhs_jac_x_work, 4, 1, zhang_lspb_ctc_rhs_jac_x_shape_in, zhang_lspb_ctc_rhs_jac_x_shape_out},
  {"zhang_lspb_ctc_outputs", zhang_lspb_ctc_outputs, zhang_lspb_ctc_outputs_work, 4, 8, zhang_lspb_ctc_outputs_shape_in, zhang_lspb_ctc_outputs_shape_out},
  {"zhang_lspb_ctc_tracking_state", zhang_lspb_ctc_tracking_state, zhang_lspb_ctc_tracking_state_work, 3, 1, zhang_lspb_ctc_tracking_state_shape_in, zhang_lspb_ctc_tracking_state_shape_out},
  {"zhang_lspb_ctc_digital_step", zhang_lspb_ctc_digital_step, zhang_lspb_ctc_digital_step_work, 4, 2, zhang_lspb_ctc_digital_step_shape_in, zhang_lspb_ctc_digital_step_shape_out},
  {"zhang_lspb_ctc_digital_rhs", zhang_lspb_ctc_digital_rhs, zhang_lspb_ctc_digital_rhs_work, 4, 1, zhang_lspb_ctc_digital_rhs_shape_in, zhang_lspb_ctc_digital_rhs_shape_out},
  {"zhang_lspb_ctc_digital_rhs_jac_x", zhang_lspb_ctc_digital_rhs_jac_x, zhang_lspb_ctc_digital_rhs_jac_x_work, 4, 1, zhang_lspb_ctc_digital_rhs_jac_x_shape_in, zhang_lspb_ctc_digital_rhs_jac_x_shape_out},
  {"zhang_lspb_ctc_digital_jump", zhang_lspb_ctc_digital_jump, zhang_lspb_ctc_digital_jump_work, 4, 1, zhang_lspb_ctc_digital_jump_shape_in, zhang_lspb_ctc_digital_jump_shape_out},
  {"zhang_lspb_ctc_digital_outputs", zhang_lspb_ctc_digital_outputs, zhang_lspb_ctc_digital_outputs_work, 4, 9, zhang_lspb_ctc_digital_outputs_shape_in, zhang_lspb_ctc_digital_outputs_shape_out},
  {"zhang_lspb_none_rhs", zhang_lspb_none_rhs, zhang_lspb_none_rhs_work, 4, 1, zhang_lspb_none_rhs_shape_in, zhang_lspb_none_rhs_shape_out},
  {"zhang_lspb_none_rhs_jac_x", zhang_lspb_none_rhs_jac_x, zhang_lspb_none_rhs_jac_x_work, 4, 1, zhang_lspb_none_rhs_jac_x_shape_in, zhang_lspb_none_rhs_jac_x_shape_out},
  {"zhang_lspb_none_outputs", zhang_lspb_none_outputs, zhang_lspb_none_outputs_work, 4, 8, zhang_lspb_none_outputs_shape_in, zhang_lspb_none_outputs_shape_out},
  {"zhang_lspb_none_digital_step", zhang_lspb_none_digital_step, zhang_lspb_none_digital_step_work, 4, 2, zhang_lspb_none_digital_step_shape_in, zhang_lspb_none_digital_step_shape_out},
  {"zhang_lspb_none_digital_rhs", zhang_lspb_none_digital_rhs, zhang_lspb_none_digital_rhs_work, 4, 1, zhang_lspb_none_digital_rhs_shape_in, zhang_lspb_none_digital_rhs_shape_out},
  {"zhang_lspb_none_digital_rhs_jac_x", zhang_lspb_none_digital_rhs_jac_x, zhang_lspb_none_digital_rhs_jac_x_work, 4, 1, zhang_lspb_none_digital_rhs_jac_x_shape_in, zhang_lspb_none_digital_rhs_jac_x_shape_out},
  {"zhang_lspb_none_digital_jump", zhang_lspb_none_digital_jump, zhang_lspb_none_digital_jump_work, 4, 1, zhang_lspb_none_digital_jump_shape_in, zhang_lspb_none_digital_jump_shape_out},
  {"zhang_lspb_none_digital_outputs", zhang_lspb_none_digital_outputs, zhang_lspb_none_digital_outputs_work, 4, 9, zhang_lspb_none_digital_outputs_shape_in, zhang_lspb_none_digital_outputs_shape_out},
  {"zhang_lspb_drive_pid_rhs", zhang_lspb_drive_pid_rhs, zhang_lspb_drive_pid_rhs_work, 4, 1, zhang_lspb_drive_pid_rhs_shape_in, zhang_lspb_drive_pid_rhs_shape_out},
  {"zhang_lspb_drive_pid_rhs_jac_x", zhang_lspb_drive_pid_rhs_jac_x, zhang_lspb_drive_pid_rhs_jac_x_work, 4, 1, zhang_lspb_drive_pid_rhs_jac_x_shape_in, zhang_lspb_drive_pid_rhs_jac_x_shape_out},
  {"zhang_lspb_drive_pid_outputs", zhang_lspb_drive_pid_outputs, zhang_lspb_drive_pid_outputs_work, 4, 8, zhang_lspb_drive_pid_outputs_shape_in, zhang_lspb_drive_pid_outputs_shape_out},
  {"zhang_lspb_drive_pid_tracking_state", zhang_lspb_drive_pid_tracking_state, zhang_lspb_drive_pid_tracking_state_work, 3, 1, zhang_lspb_drive_pid_tracking_state_shape_in, zhang_lspb_drive_pid_tracking_state_shape_out},
  {"zhang_lspb_drive_pid_x3_rhs", zhang_lspb_drive_pid_x3_rhs, zhang_lspb_drive_pid_x3_rhs_work, 4, 1, zhang_lspb_drive_pid_x3_rhs_shape_in, zhang_lspb_drive_pid_x3_rhs_shape_out},
  {"zhang_lspb_drive_pid_x3_rhs_jac_x", zhang_lspb_drive_pid_x3_rhs_jac_x, zhang_lspb_drive_pid_x3_rhs_jac_x_work, 4, 1, zhang_lspb_drive_pid_x3_rhs_jac_x_shape_in, zhang_lspb_drive_pid_x3_rhs_jac_x_shape_out},
  {"zhang_lspb_drive_pid_x3_outputs", zhang_lspb_drive_pid_x3_outputs, zhang_lspb_drive_pid_x3_outputs_work, 4, 8, zhang_lspb_drive_pid_x3_outputs_shape_in, zhang_lspb_drive_pid_x3_outputs_shape_out},
  {"zhang_lspb_drive_pid_x3_tracking_state", zhang_lspb_drive_pid_x3_tracking_state, zhang_lspb_drive_pid_x3_tracking_state_work, 3, 1, zhang_lspb_drive_pid_x3_tracking_state_shape_in, zhang_lspb_drive_pid_x3_tracking_state_shape_out},
  {"zhang_lspb_drive_pid_digital_step", zhang_lspb_drive_pid_digital_step, zhang_lspb_drive_pid_digital_step_work, 4, 2, zhang_lspb_drive_pid_digital_step_shape_in, zhang_lspb_drive_pid_digital_step_shape_out},
  {"zhang_lspb_drive_pid_digital_rhs", zhang_lspb_drive_pid_digital_rhs, zhang_lspb_drive_pid_digital_rhs_work, 4, 1, zhang_lspb_drive_pid_digital_rhs_shape_in, zhang_lspb_drive_pid_digital_rhs_shape_out},
  {"zhang_lspb_drive_pid_digital_rhs_jac_x", zhang_lspb_drive_pid_digital_rhs_jac_x, zhang_lspb_drive_pid_digital_rhs_jac_x_work, 4, 1, zhang_lspb_drive_pid_digital_rhs_jac_x_shape_in, zhang_lspb_drive_pid_digital_rhs_jac_x_shape_out},
  {"zhang_lspb_drive_pid_digital_jump", zhang_lspb_drive_pid_digital_jump, zhang_lspb_drive_pid_digital_jump_work, 4, 1, zhang_lspb_drive_pid_digital_jump_shape_in, zhang_lspb_drive_pid_digital_jump_shape_out},
  {"zhang_lspb_drive_pid_digital_outputs", zhang_lspb_drive_pid_digital_outputs, zhang_lspb_drive_pid_digital_outputs_work, 4, 9, zhang_lspb_drive_pid_digital_outputs_shape_in, zhang_lspb_drive_pid_digital_outputs_shape_out},
  {"zhang_sinusoid_reference", zhang_sinusoid_reference, zhang_sinusoid_reference_work, 2, 6, zhang_sinusoid_reference_shape_in, zhang_sinusoid_reference_shape_out},
  {"zhang_sinusoid_pid_rhs", zhang_sinusoid_pid_rhs, zhang_sinusoid_pid_rhs_work, 4, 1, zhang_sinusoid_pid_rhs_shape_in, zhang_sinusoid_pid_rhs_shape_out},
  {"zhang_sinusoid_pid_rhs_jac_x", zhang_sinusoid_pid_rhs_jac_x, zhang_sinusoid_pid_rhs_jac_x_work, 4, 1, zhang_sinusoid_pid_rhs_jac_x_shape_in, zhang_sinusoid_pid_rhs_jac_x_shape_out},
  {"zhang_sinusoid_pid_outputs", zhang_sinusoid_pid_outputs, zhang_sinusoid_pid_outputs_work, 4, 8, zhang_sinusoid_pid_outputs_shape_in, zhang_sinusoid_pid_outputs_shape_out},
  {"zhang_sinusoid_pid_tracking_state", zhang_sinusoid_pid_tracking_state, zhang_sinusoid_pid_tracking_state_work, 3, 1, zhang_sinusoid_pid_tracking_state_shape_in, zhang_sinusoid_pid_tracking_state_shape_out},
  {"zhang_sinusoid_pid_digital_step", zhang_sinusoid_pid_digital_step, zhang_sinusoid_pid_digital_step_work, 4, 2, zhang_sinusoid_pid_digital_step_shape_in, zhang_sinusoid_pid_digital_step_shape_out},
  {"zhang_sinusoid_pid_digital_rhs", zhang_sinusoid_pid_digital_rhs, zhang_sinusoid_pid_digital_rhs_work, 4, 1, zhang_sinusoid_pid_digital_rhs_shape_in, zhang_sinusoid_pid_digital_rhs_shape_out},
  {"zhang_sinusoid_pid_digital_rhs_jac_x", zhang_sinusoid_pid_digital_rhs_jac_x, zhang_sinusoid_pid_digital_rhs_jac_x_work, 4, 1, zhang_sinusoid_pid_digital_rhs_jac_x_shape_in, zhang_sinusoid_pid_digital_rhs_jac_x_shape_out},
  {"zhang_sinusoid_pid_digital_jump", zhang_sinusoid_pid_digital_jump, zhang_sinusoid_pid_digital_jump_work, 4, 1, zhang_sinusoid_pid_digital_jump_shape_in, zhang_sinusoid_pid_digital_jump_shape_out},
  {"zhang_sinusoid_pid_digital_outputs", zhang_sinusoid_pid_digital_outputs, zhang_sinusoid_pid_digital_outputs_work, 4, 9, zhang_sinusoid_pid_digital_outputs_shape_in, zhang_sinusoid_pid_digital_outputs_shape_out},
  {"zhang_sinusoid_smc_rhs", zhang_sinusoid_smc_rhs, zhang_sinusoid_smc_rhs_work, 4, 1, zhang_sinusoid_smc_rhs_shape_in, zhang_sinusoid_smc_rhs_shape_out},
  {"zhang_sinusoid_smc_rhs_jac_x", zhang_sinusoid_smc_rhs_jac_x, zhang_sinusoid_smc_rhs_jac_x_work, 4, 1, zhang_sinusoid_smc_rhs_jac_x_shape_in, zhang_sinusoid_smc_rhs_jac_x_shape_out},
  {"zhang_sinusoid_smc_outputs", zhang_sinusoid_smc_outputs, zhang_sinusoid_smc_outputs_work, 4, 8, zhang_sinusoid_smc_outputs_shape_in, zhang_sinusoid_smc_outputs_shape_out},
  {"zhang_sinusoid_smc_digital_step", zhang_sinusoid_smc_digital_step, zhang_sinusoid_smc_digital_step_work, 4, 2, zhang_sinusoid_smc_digital_step_shape_in, zhang_sinusoid_smc_digital_step_shape_out},
  {"zhang_sinusoid_smc_digital_rhs", zhang_sinusoid_smc_digital_rhs, zhang_sinusoid_smc_digital_rhs_work, 4, 1, zhang_sinusoid_smc_digital_rhs_shape_in, zhang_sinusoid_smc_digital_rhs_shape_out},
  {"zhang_sinusoid_smc_digital_rhs_jac_x", zhang_sinusoid_smc_digital_rhs_jac_x, zhang_sinusoid_smc_digital_rhs_jac_x_work, 4, 1, zhang_sinusoid_smc_digital_rhs_jac_x_shape_in, zhang_sinusoid_smc_digital_rhs_jac_x_shape_out},
  {"zhang_sinusoid_smc_digital_jump", zhang_sinusoid_smc_digital_jump, zhang_sinusoid_smc_digital_jump_work, 4, 1, zhang_sinusoid_smc_digital_jump_shape_in, zhang_sinusoid_smc_digital_jump_shape_out},
  {"zhang_sinusoid_smc_digital_outputs", zhang_sinusoid_smc_digital_outputs, zhang_sinusoid_smc_digital_outputs_work, 4, 9, zhang_sinusoid_smc_digital_outputs_shape_in, zhang_sinusoid_smc_digital_outputs_shape_out},
  {"zhang_sinusoid_ctc_rhs", zhang_sinusoid_ctc_rhs, zhang_sinusoid_ctc_rhs_work, 4, 1, zhang_sinusoid_ctc_rhs_shape_in, zhang_sinusoid_ctc_rhs_shape_out},
  {"zhang_sinusoid_ctc_rhs_jac_x", zhang_sinusoid_ctc_rhs_jac_x, zhang_sinusoid_ctc_rhs_jac_x_work, 4, 1, zhang_sinusoid_ctc_rhs_jac_x_shape_in, zhang_sinusoid_ctc_rhs_jac_x_shape_out},
  {"zhang_sinusoid_ctc_outputs", zhang_sinusoid_ctc_outputs, zhang_sinusoid_ctc_outputs_work, 4, 8, zhang_sinusoid_ctc_outputs_shape_in, zhang_sinusoid_ctc_outputs_shape_out},
  {"zhang_sinusoid_ctc_tracking_state", zhang_sinusoid_ctc_tracking_state, zhang_sinusoid_ctc_tracking_state_work, 3, 1, zhang_sinusoid_ctc_tracking_state_shape_in, zhang_sinusoid_ctc_tracking_state_shape_out},
  {"zhang_sinusoid_ctc_digital_step", zhang_sinusoid_ctc_digital_step, zhang_sinusoid_ctc_digital_step_work, 4, 2, zhang_sinusoid_ctc_digital_step_shape_in, zhang_sinusoid_ctc_digital_step_shape_out},
  {"zhang_sinusoid_ctc_digital_rhs", zhang_sinusoid_ctc_digital_rhs, zhang_sinusoid_ctc_digital_rhs_work, 4, 1, zhang_sinusoid_ctc_digital_rhs_shape_in, zhang_sinusoid_ctc_digital_rhs_shape_out},
  {"zhang_sinusoid_ctc_digital_rhs_jac_x", zhang_sinusoid_ctc_digital_rhs_jac_x, zhang_sinusoid_ctc_digital_rhs_jac_x_work, 4, 1, zhang_sinusoid_ctc_digital_rhs_jac_x_shape_in, zhang_sinusoid_ctc_digital_rhs_jac_x_shape_out},
  {"zhang_sinusoid_ctc_digital_jump", zhang_sinusoid_ctc_digital_jump, zhang_sinusoid_ctc_digital_jump_work, 4, 1, zhang_sinusoid_ctc_digital_jump_shape_in, zhang_sinusoid_ctc_digital_jump_shape_out},
  {"zhang_sinusoid_ctc_digital_outputs", zhang_sinusoid_ctc_digital_outputs, zhang_sinusoid_ctc_digital_outputs_work, 4, 9, zhang_sinusoid_ctc_digital_outputs_shape_in, zhang_sinusoid_ctc_digital_outputs_shape_out},
  {"zhang_sinusoid_none_rhs", zhang_sinusoid_none_rhs, zhang_sinusoid_none_rhs_work, 4, 1, zhang_sinusoid_none_rhs_shape_in, zhang_sinusoid_none_rhs_shape_out},
  {"zhang_sinusoid_none_rhs_jac_x", zhang_sinusoid_none_rhs_jac_x, zhang_sinusoid_none_rhs_jac_x_work, 4, 1, zhang_sinusoid_none_rhs_jac_x_shape_in, zhang_sinusoid_none_rhs_jac_x_shape_out},
  {"zhang_sinusoid_none_outputs", zhang_sinusoid_none_outputs, zhang_sinusoid_none_outputs_work, 4, 8, zhang_sinusoid_none_outputs_shape_in, zhang_sinusoid_none_outputs_shape_out},
  {"zhang_sinusoid_none_digital_step", zhang_sinusoid_none_digital_step, zhang_sinusoid_none_digital_step_work, 4, 2, zhang_sinusoid_none_digital_step_shape_in, zhang_sinusoid_none_digital_step_shape_out},
  {"zhang_sinusoid_none_digital_rhs", zhang_sinusoid_none_digital_rhs, zhang_sinusoid_none_digital_rhs_work, 4, 1, zhang_sinusoid_none_digital_rhs_shape_in, zhang_sinusoid_none_digital_rhs_shape_out},
  {"zhang_sinusoid_none_digital_rhs_jac_x", zhang_sinusoid_none_digital_rhs_jac_x, zhang_sinusoid_none_digital_rhs_jac_x_work, 4, 1, zhang_sinusoid_none_digital_rhs_jac_x_shape_in, zhang_sinusoid_none_digital_rhs_jac_x_shape_out},
  {"zhang_sinusoid_none_digital_jump", zhang_sinusoid_none_digital_jump, zhang_sinusoid_none_digital_jump_work, 4, 1, zhang_sinusoid_none_digital_jump_shape_in, zhang_sinusoid_none_digital_jump_shape_out},
  {"zhang_sinusoid_none_digital_outputs", zhang_sinusoid_none_digital_outputs, zhang_sinusoid_none_digital_outputs_work, 4, 9, zhang_sinusoid_none_digital_outputs_shape_in, zhang_sinusoid_none_digital_outputs_shape_out},
  {"zhang_sinusoid_drive_pid_rhs", zhang_sinusoid_drive_pid_rhs, zhang_sinusoid_drive_pid_rhs_work, 4, 1, zhang_sinusoid_drive_pid_rhs_shape_in, zhang_sinusoid_drive_pid_rhs_shape_out},
  {"zhang_sinusoid_drive_pid_rhs_jac_x", zhang_sinusoid_drive_pid_rhs_jac_x, zhang_sinusoid_drive_pid_rhs_jac_x_work, 4, 1, zhang_sinusoid_drive_pid_rhs_jac_x_shape_in, zhang_sinusoid_drive_pid_rhs_jac_x_shape_out},
  {"zhang_sinusoid_drive_pid_outputs", zhang_sinusoid_drive_pid_outputs, zhang_sinusoid_drive_pid_outputs_work, 4, 8, zhang_sinusoid_drive_pid_outputs_shape_in, zhang_sinusoid_drive_pid_outputs_shape_out},
  {"zhang_sinusoid_drive_pid_tracking_state", zhang_sinusoid_drive_pid_tracking_state, zhang_sinusoid_drive_pid_tracking_state_work, 3, 1, zhang_sinusoid_drive_pid_tracking_state_shape_in, zhang_sinusoid_drive_pid_tracking_state_shape_out},
  {"zhang_sinusoid_drive_pid_x3_rhs", zhang_sinusoid_drive_pid_x3_rhs, zhang_sinusoid_drive_pid_x3_rhs_work, 4, 1, zhang_sinusoid_drive_pid_x3_rhs_shape_in, zhang_sinusoid_drive_pid_x3_rhs_shape_out},
  {"zhang_sinusoid_drive_pid_x3_rhs_jac_x", zhang_sinusoid_drive_pid_x3_rhs_jac_x, zhang_sinusoid_drive_pid_x3_rhs_jac_x_work, 4, 1, zhang_sinusoid_drive_pid_x3_rhs_jac_x_shape_in, zhang_sinusoid_drive_pid_x3_rhs_jac_x_shape_out},
  {"zhang_sinusoid_drive_pid_x3_outputs", zhang_sinusoid_drive_pid_x3_outputs, zhang_sinusoid_drive_pid_x3_outputs_work, 4, 8, zhang_sinusoid_drive_pid_x3_outputs_shape_in, zhang_sinusoid_drive_pid_x3_outputs_shape_out},
  {"zhang_sinusoid_drive_pid_x3_tracking_state", zhang_sinusoid_drive_pid_x3_tracking_state, zhang_sinusoid_drive_pid_x3_tracking_state_work, 3, 1, zhang_sinusoid_drive_pid_x3_tracking_state_shape_in, zhang_sinusoid_drive_pid_x3_tracking_state_shape_out},
  {"zhang_sinusoid_drive_pid_digital_step", zhang_sinusoid_drive_pid_digital_step, zhang_sinusoid_drive_pid_digital_step_work, 4, 2, zhang_sinusoid_drive_pid_digital_step_shape_in, zhang_sinusoid_drive_pid_digital_step_shape_out},
  {"zhang_sinusoid_drive_pid_digital_rhs", zhang_sinusoid_drive_pid_digital_rhs, zhang_sinusoid_drive_pid_digital_rhs_work, 4, 1, zhang_sinusoid_drive_pid_digital_rhs_shape_in, zhang_sinusoid_drive_pid_digital_rhs_shape_out},
  {"zhang_sinusoid_drive_pid_digital_rhs_jac_x", zhang_sinusoid_drive_pid_digital_rhs_jac_x, zhang_sinusoid_drive_pid_digital_rhs_jac_x_work, 4, 1, zhang_sinusoid_drive_pid_digital_rhs_jac_x_shape_in, zhang_sinusoid_drive_pid_digital_rhs_jac_x_shape_out},
  {"zhang_sinusoid_drive_pid_digital_jump", zhang_sinusoid_drive_pid_digital_jump, zhang_sinusoid_drive_pid_digital_jump_work, 4, 1, zhang_sinusoid_drive_pid_digital_jump_shape_in, zhang_sinusoid_drive_pid_digital_jump_shape_out},
  {"zhang_sinusoid_drive_pid_digital_outputs", zhang_sinusoid_drive_pid_digital_outputs, zhang_sinusoid_drive_pid_digital_outputs_work, 4, 9, zhang_sinusoid_drive_pid_digital_outputs_shape_in, zhang_sinusoid_drive_pid_digital_outputs_shape_out},
  {"ngamsom_mass_matrix", ngamsom_mass_matrix, ngamsom_mass_matrix_work, 2, 1, ngamsom_mass_matrix_shape_in, ngamsom_mass_matrix_shape_out},
  {"ngamsom_coriolis_matrix", ngamsom_coriolis_matrix, ngamsom_coriolis_matrix_work, 3, 1, ngamsom_coriolis_matrix_shape_in, ngamsom_coriolis_matrix_shape_out},
  {"ngamsom_gravity", ngamsom_gravity, ngamsom_gravity_work, 2, 1, ngamsom_gravity_shape_in, ngamsom_gravity_shape_out},
  {"ngamsom_bias", ngamsom_bias, ngamsom_bias_work, 3, 1, ngamsom_bias_shape_in, ngamsom_bias_shape_out},
  {"ngamsom_forward_dynamics", ngamsom_forward_dynamics, ngamsom_forward_dynamics_work, 4, 1, ngamsom_forward_dynamics_shape_in, ngamsom_forward_dynamics_shape_out},
  {"ngamsom_inverse_dynamics", ngamsom_inverse_dynamics, ngamsom_inverse_dynamics_work, 4, 1, ngamsom_inverse_dynamics_shape_in, ngamsom_inverse_dynamics_shape_out},
  {"ngamsom_forward_dynamics_jac", ngamsom_forward_dynamics_jac, ngamsom_forward_dynamics_jac_work, 4, 3, ngamsom_forward_dynamics_jac_shape_in, ngamsom_forward_dynamics_jac_shape_out},
  {"ngamsom_energy", ngamsom_energy, ngamsom_energy_work, 3, 2, ngamsom_energy_shape_in, ngamsom_energy_shape_out},
  {"ngamsom_rhs", ngamsom_rhs, ngamsom_rhs_work, 4, 1, ngamsom_rhs_shape_in, ngamsom_rhs_shape_out},
  {"ngamsom_rhs_jac_x", ngamsom_rhs_jac_x, ngamsom_rhs_jac_x_work, 4, 1, ngamsom_rhs_jac_x_shape_in, ngamsom_rhs_jac_x_shape_out},
  {"ngamsom_fk", ngamsom_fk, ngamsom_fk_work, 2, 1, ngamsom_fk_shape_in, ngamsom_fk_shape_out},
  {"ngamsom_jacobian", ngamsom_jacobian, ngamsom_jacobian_work, 2, 1, ngamsom_jacobian_shape_in, ngamsom_jacobian_shape_out},
  {"ngamsom_fk_vel", ngamsom_fk_vel, ngamsom_fk_vel_work, 3, 1, ngamsom_fk_vel_shape_in, ngamsom_fk_vel_shape_out},
  {"ngamsom_fk_acc", ngamsom_fk_acc, ngamsom_fk_acc_work, 4, 1, ngamsom_fk_acc_shape_in, ngamsom_fk_acc_shape_out},
  {"ngamsom_ik", ngamsom_ik, ngamsom_ik_work, 3, 1, ngamsom_ik_shape_in, ngamsom_ik_shape_out},
  {"ngamsom_ik_vel", ngamsom_ik_vel, ngamsom_ik_vel_work, 3, 1, ngamsom_ik_vel_shape_in, ngamsom_ik_vel_shape_out},
  {"ngamsom_ik_acc", ngamsom_ik_acc, ngamsom_ik_acc_work, 4, 1, ngamsom_ik_acc_shape_in, ngamsom_ik_acc_shape_out},
  {"ngamsom_error_lin", ngamsom_error_lin, ngamsom_error_lin_work, 3, 2, ngamsom_error_lin_shape_in, ngamsom_error_lin_shape_out},
  {"ngamsom_perturbation", ngamsom_perturbation, ngamsom_perturbation_work, 3, 1, ngamsom_perturbation_shape_in, ngamsom_perturbation_shape_out},
  {"ngamsom_floquet_rhs", ngamsom_floquet_rhs, ngamsom_floquet_rhs_work, 3, 1, ngamsom_floquet_rhs_shape_in, ngamsom_floquet_rhs_shape_out},
  {"ngamsom_lspb_reference", ngamsom_lspb_reference, ngamsom_lspb_reference_work, 2, 6, ngamsom_lspb_reference_shape_in, ngamsom_lspb_reference_shape_out},
  {"ngamsom_lspb_pid_rhs", ngamsom_lspb_pid_rhs, ngamsom_lspb_pid_rhs_work, 4, 1, ngamsom_lspb_pid_rhs_shape_in, ngamsom_lspb_pid_rhs_shape_out},
  {"ngamsom_lspb_pid_rhs_jac_x", ngamsom_lspb_pid_rhs_jac_x, ngamsom_lspb_pid_rhs_jac_x_work, 4, 1, ngamsom_lspb_pid_rhs_jac_x_shape_in, ngamsom_lspb_pid_rhs_jac_x_shape_out},
  {"ngamsom_lspb_pid_outputs", ngamsom_lspb_pid_outputs, ngamsom_lspb_pid_outputs_work, 4, 8, ngamsom_lspb_pid_outputs_shape_in, ngamsom_lspb_pid_outputs_shape_out},
  {"ngamsom_lspb_pid_tracking_state", ngamsom_lspb_pid_tracking_state, ngamsom_lspb_pid_tracking_state_work, 3, 1, ngamsom_lspb_pid_tracking_state_shape_in, ngamsom_lspb_pid_tracking_state_shape_out},
  {"ngamsom_lspb_pid_digital_step", ngamsom_lspb_pid_digital_step, ngamsom_lspb_pid_digital_step_work, 4, 2, ngamsom_lspb_pid_digital_step_shape_in, ngamsom_lspb_pid_digital_step_shape_out},
  {"ngamsom_lspb_pid_digital_rhs", ngamsom_lspb_pid_digital_rhs, ngamsom_lspb_pid_digital_rhs_work, 4, 1, ngamsom_lspb_pid_digital_rhs_shape_in, ngamsom_lspb_pid_digital_rhs_shape_out},
  {"ngamsom_lspb_pid_digital_rhs_jac_x", ngamsom_lspb_pid_digital_rhs_jac_x, ngamsom_lspb_pid_digital_rhs_jac_x_work, 4, 1, ngamsom_lspb_pid_digital_rhs_jac_x_shape_in, ngamsom_lspb_pid_digital_rhs_jac_x_shape_out},
  {"ngamsom_lspb_pid_digital_jump", ngamsom_lspb_pid_digital_jump, ngamsom_lspb_pid_digital_jump_work, 4, 1, ngamsom_lspb_pid_digital_jump_shape_in, ngamsom_lspb_pid_digital_jump_shape_out},
  {"ngamsom_lspb_pid_digital_outputs", ngamsom_lspb_pid_digital_outputs, ngamsom_lspb_pid_digital_outputs_work, 4, 9, ngamsom_lspb_pid_digital_outputs_shape_in, ngamsom_lspb_pid_digital_outputs_shape_out},
  {"ngamsom_lspb_smc_rhs", ngamsom_lspb_smc_rhs, ngamsom_lspb_smc_rhs_work, 4, 1, ngamsom_lspb_smc_rhs_shape_in, ngamsom_lspb_smc_rhs_shape_out},
  {"ngamsom_lspb_smc_rhs_jac_x", ngamsom_lspb_smc_rhs_jac_x, ngamsom_lspb_smc_rhs_jac_x_work, 4, 1, ngamsom_lspb_smc_rhs_jac_x_shape_in, ngamsom_lspb_smc_rhs_jac_x_shape_out},
  {"ngamsom_lspb_smc_outputs", ngamsom_lspb_smc_outputs, ngamsom_lspb_smc_outputs_work, 4, 8, ngamsom_lspb_smc_outputs_shape_in, ngamsom_lspb_smc_outputs_shape_out},
  {"ngamsom_lspb_smc_digital_step", ngamsom_lspb_smc_digital_step, ngamsom_lspb_smc_digital_step_work, 4, 2, ngamsom_lspb_smc_digital_step_shape_in, ngamsom_lspb_smc_digital_step_shape_out},
  {"ngamsom_lspb_smc_digital_rhs", ngamsom_lspb_smc_digital_rhs, ngamsom_lspb_smc_digital_rhs_work, 4, 1, ngamsom_lspb_smc_digital_rhs_shape_in, ngamsom_lspb_smc_digital_rhs_shape_out},
  {"ngamsom_lspb_smc_digital_rhs_jac_x", ngamsom_lspb_smc_digital_rhs_jac_x, ngamsom_lspb_smc_digital_rhs_jac_x_work, 4, 1, ngamsom_lspb_smc_digital_rhs_jac_x_shape_in, ngamsom_lspb_smc_digital_rhs_jac_x_shape_out},
  {"ngamsom_lspb_smc_digital_jump", ngamsom_lspb_smc_digital_jump, ngamsom_lspb_smc_digital_jump_work, 4, 1, ngamsom_lspb_smc_digital_jump_shape_in, ngamsom_lspb_smc_digital_jump_shape_out},
  {"ngamsom_lspb_smc_digital_outputs", ngamsom_lspb_smc_digital_outputs, ngamsom_lspb_smc_digital_outputs_work, 4, 9, ngamsom_lspb_smc_digital_outputs_shape_in, ngamsom_lspb_smc_digital_outputs_shape_out},
  {"ngamsom_lspb_ctc_rhs", ngamsom_lspb_ctc_rhs, ngamsom_lspb_ctc_rhs_work, 4, 1, ngamsom_lspb_ctc_rhs_shape_in, ngamsom_lspb_ctc_rhs_shape_out},
  {"ngamsom_lspb_ctc_rhs_jac_x", ngamsom_lspb_ctc_rhs_jac_x, ngamsom_lspb_ctc_rhs_jac_x_work, 4, 1, ngamsom_lspb_ctc_rhs_jac_x_shape_in, ngamsom_lspb_ctc_rhs_jac_x_shape_out},
  {"ngamsom_lspb_ctc_outputs", ngamsom_lspb_ctc_outputs, ngamsom_lspb_ctc_outputs_work, 4, 8, ngamsom_lspb_ctc_outputs_shape_in, ngamsom_lspb_ctc_outputs_shape_out},
  {"ngamsom_lspb_ctc_tracking_state", ngamsom_lspb_ctc_tracking_state, ngamsom_lspb_ctc_tracking_state_work, 3, 1, ngamsom_lspb_ctc_tracking_state_shape_in, ngamsom_lspb_ctc_tracking_state_shape_out},
  {"ngamsom_lspb_ctc_digital_step", ngamsom_lspb_ctc_digital_step, ngamsom_lspb_ctc_digital_step_work, 4, 2, ngamsom_lspb_ctc_digital_step_shape_in, ngamsom_lspb_ctc_digital_step_shape_out},
  {"ngamsom_lspb_ctc_digital_rhs", ngamsom_lspb_ctc_digital_rhs, ngamsom_lspb_ctc_digital_rhs_work, 4, 1, ngamsom_lspb_ctc_digital_rhs_shape_in, ngamsom_lspb_ctc_digital_rhs_shape_out},
  {"ngamsom_lspb_ctc_digital_rhs_jac_x", ngamsom_lspb_ctc_digital_rhs_jac_x, ngamsom_lspb_ctc_digital_rhs_jac_x_work, 4, 1, ngamsom_lspb_ctc_digital_rhs_jac_x_shape_in, ngamsom_lspb_ctc_digital_rhs_jac_x_shape_out},
  {"ngamsom_lspb_ctc_digital_jump", ngamsom_lspb_ctc_digital_jump, ngamsom_lspb_ctc_digital_jump_work, 4, 1, ngamsom_lspb_ctc_digital_jump_shape_in, ngamsom_lspb_ctc_digital_jump_shape_out},
  {"ngamsom_lspb_ctc_digital_outputs", ngamsom_lspb_ctc_digital_outputs, ngamsom_lspb_ctc_digital_outputs_work, 4, 9, ngamsom_lspb_ctc_digital_outputs_shape_in, ngamsom_lspb_ctc_digital_outputs_shape_out},
  {"ngamsom_lspb_none_rhs", ngamsom_lspb_none_rhs, ngamsom_lspb_none_rhs_work, 4, 1, ngamsom_lspb_none_rhs_shape_in, ngamsom_lspb_none_rhs_shape_out},
  {"ngamsom_lspb_none_rhs_jac_x", ngamsom_lspb_none_rhs_jac_x, ngamsom_lspb_none_rhs_jac_x_work, 4, 1, ngamsom_lspb_none_rhs_jac_x_shape_in, ngamsom_lspb_none_rhs_jac_x_shape_out},
  {"ngamsom_lspb_none_outputs", ngamsom_lspb_none_outputs, ngamsom_lspb_none_outputs_work, 4, 8, ngamsom_lspb_none_outputs_shape_in, ngamsom_lspb_none_outputs_shape_out},
  {"ngamsom_lspb_none_digital_step", ngamsom_lspb_none_digital_step, ngamsom_lspb_none_digital_step_work, 4, 2, ngamsom_lspb_none_digital_step_shape_in, ngamsom_lspb_none_digital_step_shape_out},
  {"ngamsom_lspb_none_digital_rhs", ngamsom_lspb_none_digital_rhs, ngamsom_lspb_none_digital_rhs_work, 4, 1, ngamsom_lspb_none_digital_rhs_shape_in, ngamsom_lspb_none_digital_rhs_shape_out},
  {"ngamsom_lspb_none_digital_rhs_jac_x", ngamsom_lspb_none_digital_rhs_jac_x, ngamsom_lspb_none_digital_rhs_jac_x_work, 4, 1, ngamsom_lspb_none_digital_rhs_jac_x_shape_in, ngamsom_lspb_none_digital_rhs_jac_x_shape_out},
  {"ngamsom_lspb_none_digital_jump", ngamsom_lspb_none_digital_jump, ngamsom_lspb_none_digital_jump_work, 4, 1, ngamsom_lspb_none_digital_jump_shape_in, ngamsom_lspb_none_digital_jump_shape_out},
  {"ngamsom_lspb_none_digital_outputs", ngamsom_lspb_none_digital_outputs, ngamsom_lspb_none_digital_outputs_work, 4, 9, ngamsom_lspb_none_digital_outputs_shape_in, ngamsom_lspb_none_digital_outputs_shape_out},
  {"ngamsom_lspb_drive_pid_rhs", ngamsom_lspb_drive_pid_rhs, ngamsom_lspb_drive_pid_rhs_work, 4, 1, ngamsom_lspb_drive_pid_rhs_shape_in, ngamsom_lspb_drive_pid_rhs_shape_out},
  {"ngamsom_lspb_drive_pid_rhs_jac_x", ngamsom_lspb_drive_pid_rhs_jac_x, ngamsom_lspb_drive_pid_rhs_jac_x_work, 4, 1, ngamsom_lspb_drive_pid_rhs_jac_x_shape_in, ngamsom_lspb_drive_pid_rhs_jac_x_shape_out},
  {"ngamsom_lspb_drive_pid_outputs", ngamsom_lspb_drive_pid_outputs, ngamsom_lspb_drive_pid_outputs_work, 4, 8, ngamsom_lspb_drive_pid_outputs_shape_in, ngamsom_lspb_drive_pid_outputs_shape_out},
  {"ngamsom_lspb_drive_pid_tracking_state", ngamsom_lspb_drive_pid_tracking_state, ngamsom_lspb_drive_pid_tracking_state_work, 3, 1, ngamsom_lspb_drive_pid_tracking_state_shape_in, ngamsom_lspb_drive_pid_tracking_state_shape_out},
  {"ngamsom_lspb_drive_pid_x3_rhs", ngamsom_lspb_drive_pid_x3_rhs, ngamsom_lspb_drive_pid_x3_rhs_work, 4, 1, ngamsom_lspb_drive_pid_x3_rhs_shape_in, ngamsom_lspb_drive_pid_x3_rhs_shape_out},
  {"ngamsom_lspb_drive_pid_x3_rhs_jac_x", ngamsom_lspb_drive_pid_x3_rhs_jac_x, ngamsom_lspb_drive_pid_x3_rhs_jac_x_work, 4, 1, ngamsom_lspb_drive_pid_x3_rhs_jac_x_shape_in, ngamsom_lspb_drive_pid_x3_rhs_jac_x_shape_out},
  {"ngamsom_lspb_drive_pid_x3_outputs", ngamsom_lspb_drive_pid_x3_outputs, ngamsom_lspb_drive_pid_x3_outputs_work, 4, 8, ngamsom_lspb_drive_pid_x3_outputs_shape_in, ngamsom_lspb_drive_pid_x3_outputs_shape_out},
  {"ngamsom_lspb_drive_pid_x3_tracking_state", ngamsom_lspb_drive_pid_x3_tracking_state, ngamsom_lspb_drive_pid_x3_tracking_state_work, 3, 1, ngamsom_lspb_drive_pid_x3_tracking_state_shape_in, ngamsom_lspb_drive_pid_x3_tracking_state_shape_out},
  {"ngamsom_lspb_drive_pid_digital_step", ngamsom_lspb_drive_pid_digital_step, ngamsom_lspb_drive_pid_digital_step_work, 4, 2, ngamsom_lspb_drive_pid_digital_step_shape_in, ngamsom_lspb_drive_pid_digital_step_shape_out},
  {"ngamsom_lspb_drive_pid_digital_rhs", ngamsom_lspb_drive_pid_digital_rhs, ngamsom_lspb_drive_pid_digital_rhs_work, 4, 1, ngamsom_lspb_drive_pid_digital_rhs_shape_in, ngamsom_lspb_drive_pid_digital_rhs_shape_out},
  {"ngamsom_lspb_drive_pid_digital_rhs_jac_x", ngamsom_lspb_drive_pid_digital_rhs_jac_x, ngamsom_lspb_drive_pid_digital_rhs_jac_x_work, 4, 1, ngamsom_lspb_drive_pid_digital_rhs_jac_x_shape_in, ngamsom_lspb_drive_pid_digital_rhs_jac_x_shape_out},
  {"ngamsom_lspb_drive_pid_digital_jump", ngamsom_lspb_drive_pid_digital_jump, ngamsom_lspb_drive_pid_digital_jump_work, 4, 1, ngamsom_lspb_drive_pid_digital_jump_shape_in, ngamsom_lspb_drive_pid_digital_jump_shape_out},
  {"ngamsom_lspb_drive_pid_digital_outputs", ngamsom_lspb_drive_pid_digital_outputs, ngamsom_lspb_drive_pid_digital_outputs_work, 4, 9, ngamsom_lspb_drive_pid_digital_outputs_shape_in, ngamsom_lspb_drive_pid_digital_outputs_shape_out},
  {"ngamsom_sinusoid_reference", ngamsom_sinusoid_reference, ngamsom_sinusoid_reference_work, 2, 6, ngamsom_sinusoid_reference_shape_in, ngamsom_sinusoid_reference_shape_out},
  {"ngamsom_sinusoid_pid_rhs", ngamsom_sinusoid_pid_rhs, ngamsom_sinusoid_pid_rhs_work, 4, 1, ngamsom_sinusoid_pid_rhs_shape_in, ngamsom_sinusoid_pid_rhs_shape_out},
  {"ngamsom_sinusoid_pid_rhs_jac_x", ngamsom_sinusoid_pid_rhs_jac_x, ngamsom_sinusoid_pid_rhs_jac_x_work, 4, 1, ngamsom_sinusoid_pid_rhs_jac_x_shape_in, ngamsom_sinusoid_pid_rhs_jac_x_shape_out},
  {"ngamsom_sinusoid_pid_outputs", ngamsom_sinusoid_pid_outputs, ngamsom_sinusoid_pid_outputs_work, 4, 8, ngamsom_sinusoid_pid_outputs_shape_in, ngamsom_sinusoid_pid_outputs_shape_out},
  {"ngamsom_sinusoid_pid_tracking_state", ngamsom_sinusoid_pid_tracking_state, ngamsom_sinusoid_pid_tracking_state_work, 3, 1, ngamsom_sinusoid_pid_tracking_state_shape_in, ngamsom_sinusoid_pid_tracking_state_shape_out},
  {"ngamsom_sinusoid_pid_digital_step", ngamsom_sinusoid_pid_digital_step, ngamsom_sinusoid_pid_digital_step_work, 4, 2, ngamsom_sinusoid_pid_digital_step_shape_in, ngamsom_sinusoid_pid_digital_step_shape_out},
  {"ngamsom_sinusoid_pid_digital_rhs", ngamsom_sinusoid_pid_digital_rhs, ngamsom_sinusoid_pid_digital_rhs_work, 4, 1, ngamsom_sinusoid_pid_digital_rhs_shape_in, ngamsom_sinusoid_pid_digital_rhs_shape_out},
  {"ngamsom_sinusoid_pid_digital_rhs_jac_x", ngamsom_sinusoid_pid_digital_rhs_jac_x, ngamsom_sinusoid_pid_digital_rhs_jac_x_work, 4, 1, ngamsom_sinusoid_pid_digital_rhs_jac_x_shape_in, ngamsom_sinusoid_pid_digital_rhs_jac_x_shape_out},
  {"ngamsom_sinusoid_pid_digital_jump", ngamsom_sinusoid_pid_digital_jump, ngamsom_sinusoid_pid_digital_jump_work, 4, 1, ngamsom_sinusoid_pid_digital_jump_shape_in, ngamsom_sinusoid_pid_digital_jump_shape_out},
  {"ngamsom_sinusoid_pid_digital_outputs", ngamsom_sinusoid_pid_digital_outputs, ngamsom_sinusoid_pid_digital_outputs_work, 4, 9, ngamsom_sinusoid_pid_digital_outputs_shape_in, ngamsom_sinusoid_pid_digital_outputs_shape_out},
  {"ngamsom_sinusoid_smc_rhs", ngamsom_sinusoid_smc_rhs, ngamsom_sinusoid_smc_rhs_work, 4, 1, ngamsom_sinusoid_smc_rhs_shape_in, ngamsom_sinusoid_smc_rhs_shape_out},
  {"ngamsom_sinusoid_smc_rhs_jac_x", ngamsom_sinusoid_smc_rhs_jac_x, ngamsom_sinusoid_smc_rhs_jac_x_work, 4, 1, ngamsom_sinusoid_smc_rhs_jac_x_shape_in, ngamsom_sinusoid_smc_rhs_jac_x_shape_out},
  {"ngamsom_sinusoid_smc_outputs", ngamsom_sinusoid_smc_outputs, ngamsom_sinusoid_smc_outputs_work, 4, 8, ngamsom_sinusoid_smc_outputs_shape_in, ngamsom_sinusoid_smc_outputs_shape_out},
  {"ngamsom_sinusoid_smc_digital_step", ngamsom_sinusoid_smc_digital_step, ngamsom_sinusoid_smc_digital_step_work, 4, 2, ngamsom_sinusoid_smc_digital_step_shape_in, ngamsom_sinusoid_smc_digital_step_shape_out},
  {"ngamsom_sinusoid_smc_digital_rhs", ngamsom_sinusoid_smc_digital_rhs, ngamsom_sinusoid_smc_digital_rhs_work, 4, 1, ngamsom_sinusoid_smc_digital_rhs_shape_in, ngamsom_sinusoid_smc_digital_rhs_shape_out},
  {"ngamsom_sinusoid_smc_digital_rhs_jac_x", ngamsom_sinusoid_smc_digital_rhs_jac_x, ngamsom_sinusoid_smc_digital_rhs_jac_x_work, 4, 1, ngamsom_sinusoid_smc_digital_rhs_jac_x_shape_in, ngamsom_sinusoid_smc_digital_rhs_jac_x_shape_out},
  {"ngamsom_sinusoid_smc_digital_jump", ngamsom_sinusoid_smc_digital_jump, ngamsom_sinusoid_smc_digital_jump_work, 4, 1, ngamsom_sinusoid_smc_digital_jump_shape_in, ngamsom_sinusoid_smc_digital_jump_shape_out},
  {"ngamsom_sinusoid_smc_digital_outputs", ngamsom_sinusoid_smc_digital_outputs, ngamsom_sinusoid_smc_digital_outputs_work, 4, 9, ngamsom_sinusoid_smc_digital_outputs_shape_in, ngamsom_sinusoid_smc_digital_outputs_shape_out},
  {"ngamsom_sinusoid_ctc_rhs", ngamsom_sinusoid_ctc_rhs, ngamsom_sinusoid_ctc_rhs_work, 4, 1, ngamsom_sinusoid_ctc_rhs_shape_in, ngamsom_sinusoid_ctc_rhs_shape_out},
  {"ngamsom_sinusoid_ctc_rhs_jac_x", ngamsom_sinusoid_ctc_rhs_jac_x, ngamsom_sinusoid_ctc_rhs_jac_x_work, 4, 1, ngamsom_sinusoid_ctc_rhs_jac_x_shape_in, ngamsom_sinusoid_ctc_rhs_jac_x_shape_out},
  {"ngamsom_sinusoid_ctc_outputs", ngamsom_sinusoid_ctc_outputs, ngamsom_sinusoid_ctc_outputs_work, 4, 8, ngamsom_sinusoid_ctc_outputs_shape_in, ngamsom_sinusoid_ctc_outputs_shape_out},
  {"ngamsom_sinusoid_ctc_tracking_state", ngamsom_sinusoid_ctc_tracking_state, ngamsom_sinusoid_ctc_tracking_state_work, 3, 1, ngamsom_sinusoid_ctc_tracking_state_shape_in, ngamsom_sinusoid_ctc_tracking_state_shape_out},
  {"ngamsom_sinusoid_ctc_digital_step", ngamsom_sinusoid_ctc_digital_step, ngamsom_sinusoid_ctc_digital_step_work, 4, 2, ngamsom_sinusoid_ctc_digital_step_shape_in, ngamsom_sinusoid_ctc_digital_step_shape_out},
  {"ngamsom_sinusoid_ctc_digital_rhs", ngamsom_sinusoid_ctc_digital_rhs, ngamsom_sinusoid_ctc_digital_rhs_work, 4, 1, ngamsom_sinusoid_ctc_digital_rhs_shape_in, ngamsom_sinusoid_ctc_digital_rhs_shape_out},
  {"ngamsom_sinusoid_ctc_digital_rhs_jac_x", ngamsom_sinusoid_ctc_digital_rhs_jac_x, ngamsom_sinusoid_ctc_digital_rhs_jac_x_work, 4, 1, ngamsom_sinusoid_ctc_digital_rhs_jac_x_shape_in, ngamsom_sinusoid_ctc_digital_rhs_jac_x_shape_out},
  {"ngamsom_sinusoid_ctc_digital_jump", ngamsom_sinusoid_ctc_digital_jump, ngamsom_sinusoid_ctc_digital_jump_work, 4, 1, ngamsom_sinusoid_ctc_digital_jump_shape_in, ngamsom_sinusoid_ctc_digital_jump_shape_out},
  {"ngamsom_sinusoid_ctc_digital_outputs", ngamsom_sinusoid_ctc_digital_outputs, ngamsom_sinusoid_ctc_digital_outputs_work, 4, 9, ngamsom_sinusoid_ctc_digital_outputs_shape_in, ngamsom_sinusoid_ctc_digital_outputs_shape_out},
  {"ngamsom_sinusoid_none_rhs", ngamsom_sinusoid_none_rhs, ngamsom_sinusoid_none_rhs_work, 4, 1, ngamsom_sinusoid_none_rhs_shape_in, ngamsom_sinusoid_none_rhs_shape_out},
  {"ngamsom_sinusoid_none_rhs_jac_x", ngamsom_sinusoid_none_rhs_jac_x, ngamsom_sinusoid_none_rhs_jac_x_work, 4, 1, ngamsom_sinusoid_none_rhs_jac_x_shape_in, ngamsom_sinusoid_none_rhs_jac_x_shape_out},
  {"ngamsom_sinusoid_none_outputs", ngamsom_sinusoid_none_outputs, ngamsom_sinusoid_none_outputs_work, 4, 8, ngamsom_sinusoid_none_outputs_shape_in, ngamsom_sinusoid_none_outputs_shape_out},
  {"ngamsom_sinusoid_none_digital_step", ngamsom_sinusoid_none_digital_step, ngamsom_sinusoid_none_digital_step_work, 4, 2, ngamsom_sinusoid_none_digital_step_shape_in, ngamsom_sinusoid_none_digital_step_shape_out},
  {"ngamsom_sinusoid_none_digital_rhs", ngamsom_sinusoid_none_digital_rhs, ngamsom_sinusoid_none_digital_rhs_work, 4, 1, ngamsom_sinusoid_none_digital_rhs_shape_in, ngamsom_sinusoid_none_digital_rhs_shape_out},
  {"ngamsom_sinusoid_none_digital_rhs_jac_x", ngamsom_sinusoid_none_digital_rhs_jac_x, ngamsom_sinusoid_none_digital_rhs_jac_x_work, 4, 1, ngamsom_sinusoid_none_digital_rhs_jac_x_shape_in, ngamsom_sinusoid_none_digital_rhs_jac_x_shape_out},
  {"ngamsom_sinusoid_none_digital_jump", ngamsom_sinusoid_none_digital_jump, ngamsom_sinusoid_none_digital_jump_work, 4, 1, ngamsom_sinusoid_none_digital_jump_shape_in, ngamsom_sinusoid_none_digital_jump_shape_out},
  {"ngamsom_sinusoid_none_digital_outputs", ngamsom_sinusoid_none_digital_outputs, ngamsom_sinusoid_none_digital_outputs_work, 4, 9, ngamsom_sinusoid_none_digital_outputs_shape_in, ngamsom_sinusoid_none_digital_outputs_shape_out},
  {"ngamsom_sinusoid_drive_pid_rhs", ngamsom_sinusoid_drive_pid_rhs, ngamsom_sinusoid_drive_pid_rhs_work, 4, 1, ngamsom_sinusoid_drive_pid_rhs_shape_in, ngamsom_sinusoid_drive_pid_rhs_shape_out},
  {"ngamsom_sinusoid_drive_pid_rhs_jac_x", ngamsom_sinusoid_drive_pid_rhs_jac_x, ngamsom_sinusoid_drive_pid_rhs_jac_x_work, 4, 1, ngamsom_sinusoid_drive_pid_rhs_jac_x_shape_in, ngamsom_sinusoid_drive_pid_rhs_jac_x_shape_out},
  {"ngamsom_sinusoid_drive_pid_outputs", ngamsom_sinusoid_drive_pid_outputs, ngamsom_sinusoid_drive_pid_outputs_work, 4, 8, ngamsom_sinusoid_drive_pid_outputs_shape_in, ngamsom_sinusoid_drive_pid_outputs_shape_out},
  {"ngamsom_sinusoid_drive_pid_tracking_state", ngamsom_sinusoid_drive_pid_tracking_state, ngamsom_sinusoid_drive_pid_tracking_state_work, 3, 1, ngamsom_sinusoid_drive_pid_tracking_state_shape_in, ngamsom_sinusoid_drive_pid_tracking_state_shape_out},
  {"ngamsom_sinusoid_drive_pid_x3_rhs", ngamsom_sinusoid_drive_pid_x3_rhs, ngamsom_sinusoid_drive_pid_x3_rhs_work, 4, 1, ngamsom_sinusoid_drive_pid_x3_rhs_shape_in, ngamsom_sinusoid_drive_pid_x3_rhs_shape_out},
  {"ngamsom_sinusoid_drive_pid_x3_rhs_jac_x", ngamsom_sinusoid_drive_pid_x3_rhs_jac_x, ngamsom_sinusoid_drive_pid_x3_rhs_jac_x_work, 4, 1, ngamsom_sinusoid_drive_pid_x3_rhs_jac_x_shape_in, ngamsom_sinusoid_drive_pid_x3_rhs_jac_x_shape_out},
  {"ngamsom_sinusoid_drive_pid_x3_outputs", ngamsom_sinusoid_drive_pid_x3_outputs, ngamsom_sinusoid_drive_pid_x3_outputs_work, 4, 8, ngamsom_sinusoid_drive_pid_x3_outputs_shape_in, ngamsom_sinusoid_drive_pid_x3_outputs_shape_out},
  {"ngamsom_sinusoid_drive_pid_x3_tracking_state", ngamsom_sinusoid_drive_pid_x3_tracking_state, ngamsom_sinusoid_drive_pid_x3_tracking_state_work, 3, 1, ngamsom_sinusoid_drive_pid_x3_tracking_state_shape_in, ngamsom_sinusoid_drive_pid_x3_tracking_state_shape_out},
  {"ngamsom_sinusoid_drive_pid_digital_step", ngamsom_sinusoid_drive_pid_digital_step, ngamsom_sinusoid_drive_pid_digital_step_work, 4, 2, ngamsom_sinusoid_drive_pid_digital_step_shape_in, ngamsom_sinusoid_drive_pid_digital_step_shape_out},
  {"ngamsom_sinusoid_drive_pid_digital_rhs", ngamsom_sinusoid_drive_pid_digital_rhs, ngamsom_sinusoid_drive_pid_digital_rhs_work, 4, 1, ngamsom_sinusoid_drive_pid_digital_rhs_shape_in, ngamsom_sinusoid_drive_pid_digital_rhs_shape_out},
  {"ngamsom_sinusoid_drive_pid_digital_rhs_jac_x", ngamsom_sinusoid_drive_pid_digital_rhs_jac_x, ngamsom_sinusoid_drive_pid_digital_rhs_jac_x_work, 4, 1, ngamsom_sinusoid_drive_pid_digital_rhs_jac_x_shape_in, ngamsom_sinusoid_drive_pid_digital_rhs_jac_x_shape_out},
  {"ngamsom_sinusoid_drive_pid_digital_jump", ngamsom_sinusoid_drive_pid_digital_jump, ngamsom_sinusoid_drive_pid_digital_jump_work, 4, 1, ngamsom_sinusoid_drive_pid_digital_jump_shape_in, ngamsom_sinusoid_drive_pid_digital_jump_shape_out},
  {"ngamsom_sinusoid_drive_pid_digital_outputs", ngamsom_sinusoid_drive_pid_digital_outputs, ngamsom_sinusoid_drive_pid_digital_outputs_work, 4, 9, ngamsom_sinusoid_drive_pid_digital_outputs_shape_in, ngamsom_sinusoid_drive_pid_digital_outputs_shape_out},
};
const int scarapid_n_functions = 230;
