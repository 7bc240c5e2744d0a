"""Contains all the data models used in inputs/outputs"""

from .ball import Ball
from .ball_intersection_region import BallIntersectionRegion
from .ball_region import BallRegion
from .batch_item_decision import BatchItemDecision
from .batch_item_error import BatchItemError
from .budget_rule import BudgetRule
from .candidate_link_score import CandidateLinkScore
from .candidate_order import CandidateOrder
from .central_node_rule import CentralNodeRule
from .decision import Decision
from .decision_batch_request import DecisionBatchRequest
from .decision_batch_response import DecisionBatchResponse
from .decision_details import DecisionDetails
from .decision_details_centre import DecisionDetailsCentre
from .decision_options import DecisionOptions
from .decision_request import DecisionRequest
from .error_message import ErrorMessage
from .estimator_constants import EstimatorConstants
from .evaluate_request import EvaluateRequest
from .evaluation import Evaluation
from .field_error import FieldError
from .field_error_ctx_type_0 import FieldErrorCtxType0
from .formulation import Formulation
from .kkt_solver import KktSolver
from .limit import Limit
from .link_score import LinkScore
from .link_score_options import LinkScoreOptions
from .link_scores_request import LinkScoresRequest
from .link_scores_response import LinkScoresResponse
from .link_scores_response_options import LinkScoresResponseOptions
from .liveness import Liveness
from .lp_sources import LpSources
from .method import Method
from .method_info import MethodInfo
from .methods_response import MethodsResponse
from .objective import Objective
from .option_info import OptionInfo
from .option_info_type import OptionInfoType
from .options import Options
from .parameters import Parameters
from .point import Point
from .problem import Problem
from .provenance import Provenance
from .readiness import Readiness
from .readiness_status import ReadinessStatus
from .reading import Reading
from .regions_request import RegionsRequest
from .regions_request_on_inconsistent import RegionsRequestOnInconsistent
from .regions_request_reports import RegionsRequestReports
from .regions_response import RegionsResponse
from .report import Report
from .rounding import Rounding
from .score_method import ScoreMethod
from .status import Status
from .timings import Timings
from .validation_errors import ValidationErrors
from .version_info import VersionInfo
from .versions import Versions

__all__ = (
    "Ball",
    "BallIntersectionRegion",
    "BallRegion",
    "BatchItemDecision",
    "BatchItemError",
    "BudgetRule",
    "CandidateLinkScore",
    "CandidateOrder",
    "CentralNodeRule",
    "Decision",
    "DecisionBatchRequest",
    "DecisionBatchResponse",
    "DecisionDetails",
    "DecisionDetailsCentre",
    "DecisionOptions",
    "DecisionRequest",
    "ErrorMessage",
    "EstimatorConstants",
    "EvaluateRequest",
    "Evaluation",
    "FieldError",
    "FieldErrorCtxType0",
    "Formulation",
    "KktSolver",
    "Limit",
    "LinkScore",
    "LinkScoreOptions",
    "LinkScoresRequest",
    "LinkScoresResponse",
    "LinkScoresResponseOptions",
    "Liveness",
    "LpSources",
    "Method",
    "MethodInfo",
    "MethodsResponse",
    "Objective",
    "OptionInfo",
    "OptionInfoType",
    "Options",
    "Parameters",
    "Point",
    "Problem",
    "Provenance",
    "Readiness",
    "ReadinessStatus",
    "Reading",
    "RegionsRequest",
    "RegionsRequestOnInconsistent",
    "RegionsRequestReports",
    "RegionsResponse",
    "Report",
    "Rounding",
    "ScoreMethod",
    "Status",
    "Timings",
    "ValidationErrors",
    "VersionInfo",
    "Versions",
)
