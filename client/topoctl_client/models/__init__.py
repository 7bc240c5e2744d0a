"""Contains all the data models used in inputs/outputs"""

from .ball import Ball
from .ball_intersection_region import BallIntersectionRegion
from .ball_region import BallRegion
from .batch_item_result import BatchItemResult
from .decision import Decision
from .decision_batch_request import DecisionBatchRequest
from .decision_batch_response import DecisionBatchResponse
from .decision_options import DecisionOptions
from .decision_request import DecisionRequest
from .decision_request_method import DecisionRequestMethod
from .error_message import ErrorMessage
from .estimator_constants import EstimatorConstants
from .evaluate_request import EvaluateRequest
from .evaluation import Evaluation
from .field_error import FieldError
from .http_validation_error import HTTPValidationError
from .limit import Limit
from .liveness import Liveness
from .method_info import MethodInfo
from .methods_response import MethodsResponse
from .option_info import OptionInfo
from .option_info_type import OptionInfoType
from .options import Options
from .options_budget_rule_type_0 import OptionsBudgetRuleType0
from .options_candidate_order_type_0 import OptionsCandidateOrderType0
from .options_central_node_rule_type_0 import OptionsCentralNodeRuleType0
from .options_formulation_type_0 import OptionsFormulationType0
from .options_kkt_solver_type_0 import OptionsKktSolverType0
from .options_lp_sources_type_0 import OptionsLpSourcesType0
from .options_objective_type_0 import OptionsObjectiveType0
from .options_reading_type_0 import OptionsReadingType0
from .options_score_method_type_0 import OptionsScoreMethodType0
from .parameters import Parameters
from .point import Point
from .problem import Problem
from .provenance import Provenance
from .readiness import Readiness
from .readiness_status import ReadinessStatus
from .regions_request import RegionsRequest
from .regions_request_on_inconsistent import RegionsRequestOnInconsistent
from .regions_request_reports import RegionsRequestReports
from .regions_response import RegionsResponse
from .report import Report
from .scoring_options import ScoringOptions
from .scoring_options_central_node_rule_type_0 import ScoringOptionsCentralNodeRuleType0
from .scoring_options_reading_type_0 import ScoringOptionsReadingType0
from .scoring_options_score_method_type_0 import ScoringOptionsScoreMethodType0
from .status import Status
from .timings import Timings
from .validation_error import ValidationError
from .validation_error_context import ValidationErrorContext
from .version_info import VersionInfo
from .versions import Versions

__all__ = (
    "Ball",
    "BallIntersectionRegion",
    "BallRegion",
    "BatchItemResult",
    "Decision",
    "DecisionBatchRequest",
    "DecisionBatchResponse",
    "DecisionOptions",
    "DecisionRequest",
    "DecisionRequestMethod",
    "ErrorMessage",
    "EstimatorConstants",
    "EvaluateRequest",
    "Evaluation",
    "FieldError",
    "HTTPValidationError",
    "Limit",
    "Liveness",
    "MethodInfo",
    "MethodsResponse",
    "OptionInfo",
    "OptionInfoType",
    "Options",
    "OptionsBudgetRuleType0",
    "OptionsCandidateOrderType0",
    "OptionsCentralNodeRuleType0",
    "OptionsFormulationType0",
    "OptionsKktSolverType0",
    "OptionsLpSourcesType0",
    "OptionsObjectiveType0",
    "OptionsReadingType0",
    "OptionsScoreMethodType0",
    "Parameters",
    "Point",
    "Problem",
    "Provenance",
    "Readiness",
    "ReadinessStatus",
    "RegionsRequest",
    "RegionsRequestOnInconsistent",
    "RegionsRequestReports",
    "RegionsResponse",
    "Report",
    "ScoringOptions",
    "ScoringOptionsCentralNodeRuleType0",
    "ScoringOptionsReadingType0",
    "ScoringOptionsScoreMethodType0",
    "Status",
    "Timings",
    "ValidationError",
    "ValidationErrorContext",
    "VersionInfo",
    "Versions",
)
