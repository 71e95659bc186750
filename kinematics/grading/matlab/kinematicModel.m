classdef kinematicModel < handle
    % The course's kinematic model: the geometric Jacobian of the last frame at the geometric
    % model's current q, 6xn, angular rows first [wx wy wz vx vy vz], on the base's axes.
    % Column j: [z_j; z_j x (r_n - r_j)] (revolute), [0; z_j] (prismatic), z_j and r_j the
    % axis and origin of frame j in the base frame.
    properties
        gm  % the geometricModel
        J   % 6xn Jacobian
    end

    methods
        function self = kinematicModel(gm)
            if nargin < 1
                error('kinematicModel:arguments', 'kinematicModel(gm)');
            end
            self.gm = gm;
            self.J = zeros(6, gm.jointNumber);
        end

        function updateJacobian(self)
            n = self.gm.jointNumber;
            bTe = self.gm.getTransformWrtBase(n);
            for j = 1:n
                bTj = self.gm.getTransformWrtBase(j);
                z = bTj(1:3, 3);
                if self.gm.jointType(j) == 0
                    self.J(:, j) = [z; cross(z, bTe(1:3, 4) - bTj(1:3, 4))];
                else
                    self.J(:, j) = [zeros(3, 1); z];
                end
            end
        end
    end
end
